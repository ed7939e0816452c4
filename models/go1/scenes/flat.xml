<!-- Flat floor scene for the Go1. The floor collides with the robot (contype 1 vs the robot's conaffinity 1). -->
<mujoco model="go1 flat">
  <include file="../go1.xml"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture type="2d" name="grid" builtin="checker" rgb1="0.35 0.4 0.45" rgb2="0.3 0.33 0.38" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2" friction="1.0 0.005 0.0001"/>
  </worldbody>
</mujoco>
