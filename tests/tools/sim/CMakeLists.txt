betamu_add_cpputest(test_sim_model SOURCES test_sim_model.cpp LIBS betamu_sim)
betamu_add_cpputest(test_sim_scenarios SOURCES test_sim_scenarios.cpp LIBS betamu_sim_can betamu_canlog betamu_protocol)
betamu_add_cpputest(test_sim_realism SOURCES test_sim_realism.cpp LIBS betamu_sim_can betamu_protocol)

# The betamu-sim command line (interfaces.md): exit 0, or 2 with a message.
set(_sim $<TARGET_FILE:betamu-sim>)
set(_out ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME sim_cli_list COMMAND sh -c "${_sim} --list | grep -q '^fig4_lane_change '")
add_test(NAME sim_cli_runs COMMAND sh -c
  "${_sim} --seed 3 fig8_steer90_40kmh --log ${_out}/cli.log --truth ${_out}/cli.csv && \
   grep -q '^(1700000000\\.[0-9]\\{6\\}) vcan0 100#[0-9A-F]\\{16\\}$' ${_out}/cli.log && \
   head -n 1 ${_out}/cli.csv | grep -q '^t,beta,mu,vx,vy,yaw_rate,lat_accel,long_accel,steering_wheel_angle,' && \
   test $(wc -l < ${_out}/cli.csv) -eq 12002")
add_test(NAME sim_cli_bad_option COMMAND sh -c "${_sim} --bogus fig4_lane_change --log /dev/null 2>${_out}/e1; test $? -eq 2 && test -s ${_out}/e1")
add_test(NAME sim_cli_unknown_scenario COMMAND sh -c "${_sim} no_such_scenario --log /dev/null 2>${_out}/e2; test $? -eq 2 && grep -q 'no_such_scenario.toml: cannot read file' ${_out}/e2")
add_test(NAME sim_cli_bad_vehicle COMMAND sh -c "${_sim} --vehicle /nonexistent.toml fig4_lane_change --log /dev/null 2>${_out}/e3; test $? -eq 2 && grep -q nonexistent ${_out}/e3")
add_test(NAME sim_cli_no_output COMMAND sh -c "${_sim} fig4_lane_change 2>${_out}/e4; test $? -eq 2 && test -s ${_out}/e4")
