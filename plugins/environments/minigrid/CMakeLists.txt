imrl_add_plugin(NAME minigrid KIND environment ENTRY entry.cpp
                SOURCES minigrid.cpp world.cpp layout.cpp families.cpp state_index.cpp
                TESTS tests/traces.cpp tests/traces_test.cpp tests/world_test.cpp tests/plugin_test.cpp
                      tests/solver.cpp tests/generation_test.cpp)
if(TARGET imrl_minigrid_tests)
  # The reference traces are gzip JSONL, as they were recorded from Farama's MiniGrid.
  target_link_libraries(imrl_minigrid_tests PRIVATE ZLIB::ZLIB)
  target_compile_definitions(imrl_minigrid_tests PRIVATE
                             IMRL_MINIGRID_TRACE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/traces")
endif()
if(TARGET imrl AND (NOT DEFINED IMRL_BUILD_TESTS OR IMRL_BUILD_TESTS))
  # The suite once more with fixed layouts, the parameters that give state ids.
  set(minigrid_check_timeout)
  if(IMRL_CHECK_TIMEOUT)
    set(minigrid_check_timeout --timeout ${IMRL_CHECK_TIMEOUT})
  endif()
  add_test(NAME minigrid.conformance_fixed_layouts
           COMMAND imrl check ${minigrid_check_timeout} --params [=[{"env": "DoorKey-6x6", "layout_seeds": [1, 2, 3]}]=]
                   $<TARGET_FILE:imrl_minigrid>)
  set_tests_properties(minigrid.conformance_fixed_layouts PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")
endif()
