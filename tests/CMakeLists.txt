# One GoogleTest executable per source folder: test_<folder> from tests/<folder>/*.cpp. Every test
# carries two CTest labels, its folder and its tier:
#   unit        math and logic against independent references (a few seconds in all per folder)
#   closed_loop the controller in MuJoCo, the command line, the Go1 link over loopback UDP
#   slow        the closed-loop tests of ~20 s each (the stairs course seeds, the Go1 end-to-end walk)
# `make test` runs every tier; `make test-fast` all but slow (ctest -LE slow); `ctest -L unit` one tier.

# Discovers the tests of `target` matching the gtest `filter` and labels them with `labels` (a list).
# gtest_discover_tests cannot pass a list property (it splits its PROPERTIES on ';'), so the labels
# are set by a small CTest include file that runs after the discovered tests' own.
function(quietstep_discover target filter labels)
  string(MAKE_C_IDENTIFIER "${target}_${filter}" list)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 120 TEST_FILTER "${filter}" TEST_LIST ${list} ${ARGN})
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${list}_labels.cmake")
  file(WRITE "${script}" "if(${list})\n  set_tests_properties(\${${list}} PROPERTIES LABELS \"${labels}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

# test_<folder>, its tests labelled "<folder>;<tier>"; those matching the gtest filter `slow_filter`
# ("" = none) are labelled "<folder>;slow" instead.
function(quietstep_tests folder tier slow_filter)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main quietstep_warnings)
  target_include_directories(test_${folder} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${folder} PRIVATE QUIETSTEP_SOURCE_DIR="${QUIETSTEP_SOURCE_DIR}")
  if(slow_filter)
    quietstep_discover(test_${folder} "-${slow_filter}" "${folder};${tier}")
    quietstep_discover(test_${folder} "${slow_filter}" "${folder};slow")
  else()
    quietstep_discover(test_${folder} "*" "${folder};${tier}")
  endif()
endfunction()

quietstep_tests(common unit "" qs_common)
quietstep_tests(qp unit "" qs_qp)
quietstep_tests(model unit "" qs_model)
quietstep_tests(gait unit "" qs_gait)
quietstep_tests(planning unit "" qs_planning)
quietstep_tests(estimation unit "" qs_estimation qs_robot)
quietstep_tests(safety unit "" qs_safety)
quietstep_tests(mpc unit "" qs_mpc)
quietstep_tests(wbc unit "" qs_wbc)
quietstep_tests(robot unit "" qs_robot)
quietstep_tests(go1 unit "" qs_go1)
quietstep_tests(perception unit "" qs_perception qs_sim)
quietstep_tests(behavior unit "" qs_behavior)
quietstep_tests(control unit "" qs_control)
quietstep_tests(sim unit "" qs_sim)
quietstep_tests(experiments unit "Claims/ClaimsSmoke.*" qs_experiments)
quietstep_tests(viz unit "" qs_viz)
# Closed-loop tests: the whole controller in MuJoCo, lock-step and deterministic.
quietstep_tests(closed_loop closed_loop "Seeds/StairGuideCourse.*" qs_experiments)
# The command-line program, run as a user would.
quietstep_tests(cli closed_loop "" qs_experiments)
target_compile_definitions(test_cli PRIVATE QUIETSTEP_CLI="$<TARGET_FILE:quietstep>")
add_dependencies(test_cli quietstep)
# The Go1 back-end end to end: `quietstep robot` against `quietstep emulate-go1` over loopback UDP.
# Two real-time processes: RUN_SERIAL so no other test competes for the cores, and a hard timeout
# (the tests also kill both processes themselves).
file(GLOB hardware_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hardware/*.cpp)
if(hardware_sources)
  add_executable(test_hardware ${hardware_sources})
  target_link_libraries(test_hardware PRIVATE qs_experiments qs_hardware GTest::gtest GTest::gmock GTest::gtest_main quietstep_warnings)
  target_include_directories(test_hardware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_hardware PRIVATE QUIETSTEP_SOURCE_DIR="${QUIETSTEP_SOURCE_DIR}"
                                                   QUIETSTEP_CLI="$<TARGET_FILE:quietstep>")
  add_dependencies(test_hardware quietstep)
  set(hardware_slow "Go1EndToEnd.WalksTenSecondsOverALossyLinkThenTheWatchdogDamps")
  quietstep_discover(test_hardware "-${hardware_slow}" "hardware;closed_loop" PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
  quietstep_discover(test_hardware "${hardware_slow}" "hardware;slow" PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
endif()
