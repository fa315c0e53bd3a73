betamu_add_cpputest(test_linux_loop SOURCES test_linux_loop.cpp
                    LIBS betamu_linux_loop betamu_hal_loopback betamu_loopback_can betamu_protocol)

# betamu-linux as a program (interfaces.md): bad options and files exit 2 with a
# message (and no statistics); SIGINT / SIGTERM stop it with exit 0 after its
# statistics; the live chain canplayer -> shim -> betamu-linux -> candump -L
# agrees with betamu-replay (live_chain.sh). Each runs in a network namespace of
# its own where unshare -n works; RESOURCE_LOCK keeps them apart where it does
# not (the shim's vcan0 is then the host's one bus). Not in the sanitizer build: the
# programs run as processes there too, and the live chain is timing-bound.
if(NOT BETAMU_SANITIZE)
  set(_linux $<TARGET_FILE:betamu-linux>)
  set(_out ${CMAKE_CURRENT_BINARY_DIR})
  set(_vehicle ${PROJECT_SOURCE_DIR}/config/vehicles/compact-4wm-ev.toml)
  foreach(_case
      "bogus_option|--bogus|--bogus"
      "period_zero|--period-ms 0|period-ms"
      "period_not_a_number|--period-ms fast|period-ms"
      "duration_negative|--duration -1|duration"
      "long_ifname|--can averyveryverylongname0|not an interface name"
      "missing_vehicle|--vehicle /nonexistent/vehicle.toml|/nonexistent/vehicle.toml"
      "stray_argument|extra|extra")
    string(REPLACE "|" ";" _parts "${_case}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _args)
    list(GET _parts 2 _expect)
    add_test(NAME linux_cli_${_name} COMMAND sh -c
      "${_linux} ${_args} >${_out}/cli_${_name}.out 2>${_out}/cli_${_name}.err; rc=$?; \
       cat ${_out}/cli_${_name}.err; test $rc -eq 2 && grep -q -- '${_expect}' ${_out}/cli_${_name}.err && \
       ! grep -q cycles ${_out}/cli_${_name}.out")
  endforeach()
  # An invalid vehicle file (a value out of its range).
  add_test(NAME linux_cli_invalid_vehicle COMMAND sh -c
    "sed 's/^steering_ratio *=.*/steering_ratio = -3.0/' ${_vehicle} >${_out}/bad_vehicle.toml && \
     grep -q 'steering_ratio = -3.0' ${_out}/bad_vehicle.toml && \
     ${_linux} --vehicle ${_out}/bad_vehicle.toml 2>${_out}/cli_bad_vehicle.err; rc=$?; \
     cat ${_out}/cli_bad_vehicle.err; test $rc -eq 2 && grep -q 'bad_vehicle.toml' ${_out}/cli_bad_vehicle.err")

  set(_shim_env "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>")
  # An interface that does not exist (can0 on the shim, which has vcanN only):
  # exit 2 at once with a message naming it, no statistics; --duration bounds
  # the run should it wait instead.
  add_test(NAME linux_cli_unknown_interface
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/socketcan/run-on-shim sh -c
             "${_linux} --can can0 --duration 2 >${_out}/cli_unknown_if.out 2>${_out}/cli_unknown_if.err; rc=$?; \
              cat ${_out}/cli_unknown_if.err; echo exit $rc; test $rc -eq 2 && \
              grep -q 'can0: no such CAN interface' ${_out}/cli_unknown_if.err && \
              ! grep -q cycles ${_out}/cli_unknown_if.out")
  set_tests_properties(linux_cli_unknown_interface PROPERTIES ENVIRONMENT "${_shim_env}" TIMEOUT 60)
  foreach(_sig INT TERM)
    add_test(NAME linux_stops_on_sig${_sig}
             COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/socketcan/run-on-shim
                     ${CMAKE_CURRENT_SOURCE_DIR}/linux_stop.sh ${PROJECT_BINARY_DIR}/bin ${_sig} ${_out})
    set_tests_properties(linux_stops_on_sig${_sig} PROPERTIES ENVIRONMENT "${_shim_env}" TIMEOUT 60
                         RESOURCE_LOCK betamu_shim_vcan0)
  endforeach()

  # One configuration hash in the ECU's build-time value, betamu-linux, the
  # replay summary and BETAMU_INFO (config_hash_agreement.sh; about 3 s).
  add_test(NAME config_hash_agreement
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/socketcan/run-on-shim
                   ${CMAKE_CURRENT_SOURCE_DIR}/config_hash_agreement.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/bin ${_out}/config-hash)
  set_tests_properties(config_hash_agreement PROPERTIES ENVIRONMENT "${_shim_env}" TIMEOUT 120
                       RESOURCE_LOCK betamu_shim_vcan0)

  # The live chain over the shim, 5 s of fig5_const_steer_accel (about 8 s).
  add_test(NAME linux_live_chain_vs_replay
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_chain.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/bin ${_out}/live-chain 5 fig5_const_steer_accel default)
  set_tests_properties(linux_live_chain_vs_replay PROPERTIES ENVIRONMENT "${_shim_env}" TIMEOUT 120
                       RESOURCE_LOCK betamu_shim_vcan0)
endif()

# The whole Figure 5 maneuver (28 s real time): in the full check only.
if(NOT BETAMU_SANITIZE)
  add_test(NAME linux_live_chain_vs_replay_fig5_full
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_chain.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/live-chain-full 28
                   fig5_const_steer_accel default)
  set_tests_properties(linux_live_chain_vs_replay_fig5_full PROPERTIES
                       ENVIRONMENT "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>" TIMEOUT 300
                       LABELS slow RESOURCE_LOCK betamu_shim_vcan0)
endif()

