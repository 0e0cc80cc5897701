# A sweep split between processes: shards, gathering and status on one machine, and `imrl submit`
# against a real single-node Slurm that slurm.sh starts in a scratch folder before the Slurm tests
# and stops after them (a CTest fixture), so that the suite needs no Slurm of its own. Run by
# Debian's python3, as the other Python tests are.
find_program(IMRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

set(cluster_test ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.py)
set(slurm_sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm.sh)
set(slurm_dir ${CMAKE_CURRENT_BINARY_DIR}/slurm)
set(manifest ${PROJECT_SOURCE_DIR}/manifests/compare-motivation.json)
# The Slurm tests catch tasks while they run: with the robustness tests' world, whose steps sleep.
set(faulty_world $<TARGET_FILE:robustness_faulty_world>)

add_test(NAME cluster.shards
         COMMAND ${IMRL_SYSTEM_PYTHON} ${cluster_test} $<TARGET_FILE:imrl> ${manifest} ${faulty_world} shards_test)
set_tests_properties(cluster.shards PROPERTIES TIMEOUT 600 ENVIRONMENT "IMRL_PLUGIN_PATH=")

add_test(NAME cluster.slurm.start COMMAND ${slurm_sh} start ${slurm_dir})
add_test(NAME cluster.slurm.stop COMMAND ${slurm_sh} stop ${slurm_dir})
set_tests_properties(cluster.slurm.start PROPERTIES FIXTURES_SETUP slurm TIMEOUT 120)
set_tests_properties(cluster.slurm.stop PROPERTIES FIXTURES_CLEANUP slurm TIMEOUT 120)
add_test(NAME cluster.slurm
         COMMAND ${IMRL_SYSTEM_PYTHON} ${cluster_test} $<TARGET_FILE:imrl> ${manifest} ${faulty_world} slurm_test)
# One Slurm on fixed ports: its tests run one at a time, and apart from the rest of the suite's
# load only as far as CTest's -j allows.
set_tests_properties(cluster.slurm PROPERTIES FIXTURES_REQUIRED slurm RESOURCE_LOCK slurm TIMEOUT 900
                     ENVIRONMENT "IMRL_PLUGIN_PATH=;IMRL_TEST_SLURM_DIR=${slurm_dir}")
