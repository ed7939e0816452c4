#include "quietstep/sim/live_run.h"

#include "quietstep/sim/session.h"
#include "quietstep/viz/live_viewer.h"

namespace quietstep::sim {

void runLive(const RunOptions& options) {
  viz::LiveViewer::requireDisplay();  // before the slow set-up
  Session session(options);
  planning::VelocityCommand command = session.scriptedCommand(session.timeline().walk_start);
  viz::LiveViewerOptions view;
  view.control_dt = session.config().control_dt;
  viz::LiveViewer viewer(session.robot().mujocoModel(), session.robot().mujocoData(), view);
  viz::LiveViewerHooks hooks;
  hooks.step = [&] {
    session.tick(command);
    return session.fallReason().empty();
  };
  hooks.get_command = [&] { return viz::ViewerCommand{command.vx, command.vy, command.yaw_rate}; };
  hooks.set_command = [&](const viz::ViewerCommand& c) { command = {c.vx, c.vy, c.yaw_rate}; };
  hooks.status = [&] {
    const std::string reason = session.fallReason();
    return "mode " + std::string(behavior::toString(session.controller().mode())) + ", stairs " +
           std::string(behavior::toString(session.controller().stairPhase())) +
           (reason.empty() ? "" : "\nFELL: " + reason);
  };
  hooks.go = [&] { session.controller().handle({behavior::OperatorAction::kGo, {}}); };
  viewer.run(hooks);
}

}  // namespace quietstep::sim
