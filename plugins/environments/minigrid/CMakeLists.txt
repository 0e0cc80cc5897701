imrl_add_plugin(NAME minigrid KIND environment ENTRY entry.cpp
                SOURCES minigrid.cpp world.cpp layout.cpp families.cpp state_index.cpp
                TESTS tests/traces.cpp tests/traces_test.cpp)
if(TARGET imrl_minigrid_tests)
  # The reference traces are gzip JSONL, as they were recorded from Farama's MiniGrid.
  target_link_libraries(imrl_minigrid_tests PRIVATE ZLIB::ZLIB)
  target_compile_definitions(imrl_minigrid_tests PRIVATE
                             IMRL_MINIGRID_TRACE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/traces")
endif()
