# libimrl, used by the host, in rooms that depend downwards only:
#   src/cluster/     shards, gathering and status of a sweep split between processes, Slurm scripts
#   src/run/         the runner, evaluation, isolation, result files and the run store
#   src/experiment/  the manifest, its checks, JSON positions and signal combination
#   src/plugins/     loading plugin libraries, ELF checks, file hashes
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cpp)
# The agent loop, what runs at every step of a run, keeps the build type's optimisation, and so do
# the result files and the run store, which write every row of every run (their speed is the
# results pipeline's, docs/performance.md). The rest (manifests, loading, the cluster) is off that
# path: it compiles as the object library imrl_runtime_support, with imrl_off_loop_options, into
# the same library.
set(loop_sources run/runner.cpp run/task_world.cpp experiment/combination.cpp plugins/sdk_1_0.cpp
                 plugins/sha256.cpp run/results.cpp run/learner_reports.cpp run/run_store.cpp)
list(TRANSFORM loop_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)
set(support_sources ${runtime_sources})
list(REMOVE_ITEM support_sources ${loop_sources})
# sha256.cpp hashes the plugin files a run loads, reading each through istreambuf_iterator: in a
# combined source GCC no longer inlines that reading into it, and a run takes 1.5% more
# instructions; on its own, it compiles in a second.
set_source_files_properties(src/plugins/sha256.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_library(imrl_runtime_support OBJECT ${support_sources})
target_include_directories(imrl_runtime_support PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(imrl_runtime_support PRIVATE imrl::sdk fmt::fmt Threads::Threads ZLIB::ZLIB imrl_warnings)
target_compile_options(imrl_runtime_support PRIVATE ${imrl_off_loop_options})

add_library(imrl_runtime STATIC ${loop_sources} $<TARGET_OBJECTS:imrl_runtime_support>)
add_library(imrl::runtime ALIAS imrl_runtime)
# IMRL_SOURCES: all of them, for a program that compiles them once more (the manifest fuzz target).
set_target_properties(imrl_runtime PROPERTIES EXPORT_NAME runtime IMRL_SOURCES "${runtime_sources}")
target_include_directories(imrl_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(imrl_runtime PUBLIC imrl::sdk fmt::fmt Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:imrl_warnings>)
set_target_properties(imrl_runtime imrl_runtime_support PROPERTIES UNITY_BUILD ${IMRL_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE ${IMRL_UNITY_BATCH})
# Installed for the conformance library (imrl::conformance), which out-of-tree plugin tests link.
install(TARGETS imrl_runtime EXPORT imrl-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/imrl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
