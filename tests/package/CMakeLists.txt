# The installed package as a user outside the tree meets it. package.install installs this build
# into a prefix of its own; then, against that prefix only, the out-of-tree example and a skeleton
# of each kind from `imrl new` are configured, built, run through their CTest conformance tests
# and `imrl check`, and the example runs in a small comparison manifest.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
add_test(NAME package.install COMMAND ${CMAKE_COMMAND} -E env --unset=DESTDIR
                                      ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP imrl_package)

# The user's projects build with this build's compiler and flags: under the sanitizers they link
# the sanitized conformance library and must bring the sanitizer runtime themselves.
set(toolchain -G ${CMAKE_GENERATOR} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
              "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" "-DCMAKE_SHARED_LINKER_FLAGS=${CMAKE_SHARED_LINKER_FLAGS}"
              "-DCMAKE_MODULE_LINKER_FLAGS=${CMAKE_MODULE_LINKER_FLAGS}")
add_test(NAME package.out_of_tree_example
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_example.sh ${prefix}
                 ${PROJECT_SOURCE_DIR}/examples/out_of_tree_motivation ${CMAKE_CURRENT_BINARY_DIR}/example ${toolchain})
add_test(NAME package.new_skeletons
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/new_skeletons.sh ${prefix} ${CMAKE_CURRENT_BINARY_DIR}/skeletons
                 ${toolchain})
# Only the installed plugins: nothing from the user's own IMRL_PLUGIN_PATH.
set_tests_properties(package.out_of_tree_example package.new_skeletons PROPERTIES
                     FIXTURES_REQUIRED imrl_package ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 900)
