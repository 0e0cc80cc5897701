# The loader's tests, with fixture plugins (good and deliberately broken) built as MODULE
# libraries into a folder of their own, apart from the built-in plugin folder.
set(loader_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)

# A text file named like a library, which the loader must refuse.
file(CONFIGURE OUTPUT ${loader_fixture_dir}/not_a_library.so
     CONTENT "This is a text file with a shared-library name: the loader must refuse it politely.\n")

set(loader_fixtures)
# loader_fixture(<name> <source>): builds fixtures/<name>.so the way imrl_add_plugin builds a
# plugin (hidden visibility, no undefined symbols). With GCC, inline statics of the standard
# headers (e.g. std::to_string's digit table) would otherwise be STB_GNU_UNIQUE symbols, which make
# the dynamic linker keep the library loaded forever: the unloading tests need it to go.
function(loader_fixture name source)
  set(target loader_fixture_${name})
  add_library(${target} MODULE fixtures/${source})
  target_link_libraries(${target} PRIVATE imrl::sdk imrl_warnings)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
                        LIBRARY_OUTPUT_DIRECTORY ${loader_fixture_dir}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  set(loader_fixtures ${loader_fixtures} ${name} PARENT_SCOPE)
endfunction()

loader_fixture(good good.cpp)
loader_fixture(abi_major abi_major.cpp)
loader_fixture(abi_minor abi_minor.cpp)
loader_fixture(no_entry no_entry.cpp)
loader_fixture(entry_throws entry_throws.cpp)
loader_fixture(factory_throws factory_throws.cpp)
loader_fixture(factory_null factory_null.cpp)
loader_fixture(bad_id bad_id.cpp)
loader_fixture(bad_default bad_default.cpp)
# One fixture per fingerprint field, each claiming a value no host has.
foreach(field_value IN ITEMS "compiler|gcc-3" "stdlib|libstdc++-5-cxx11abi0" "cxx_standard|201103"
                             "json_abi|2.1.1")
  string(REPLACE "|" ";" field_value ${field_value})
  list(GET field_value 0 field)
  list(GET field_value 1 value)
  loader_fixture(fingerprint_${field} fingerprint.cpp)
  target_compile_definitions(loader_fixture_fingerprint_${field} PRIVATE FIXTURE_FIELD=${field}
                             FIXTURE_VALUE="${value}")
endforeach()

add_executable(loader_tests loader_test.cpp)
target_link_libraries(loader_tests PRIVATE imrl::runtime GTest::gtest GTest::gtest_main imrl_warnings)
target_include_directories(loader_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
target_compile_definitions(loader_tests PRIVATE FIXTURE_NOT_A_LIBRARY="${loader_fixture_dir}/not_a_library.so")
foreach(name IN LISTS loader_fixtures)
  string(TOUPPER ${name} upper)
  add_dependencies(loader_tests loader_fixture_${name})
  target_compile_definitions(loader_tests PRIVATE FIXTURE_${upper}="$<TARGET_FILE:loader_fixture_${name}>")
endforeach()
gtest_discover_tests(loader_tests TEST_PREFIX "loader." DISCOVERY_TIMEOUT 60)

# Plugins built against the SDK as released at ABI 1.0 (sdk-1.0/, a frozen copy), which this host
# must load and run unchanged, through adapters.
set(legacy_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures-1.0)
set(legacy_fixture_targets)
foreach(name legacy_world legacy_learner legacy_signal)
  set(target loader_fixture_${name})
  add_library(${target} MODULE fixtures_1_0/${name}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sdk-1.0 ${CMAKE_CURRENT_SOURCE_DIR}/fixtures_1_0)
  target_compile_features(${target} PRIVATE cxx_std_20)
  target_compile_definitions(${target} PRIVATE BOOST_DLL_USE_STD_FS)
  target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json Boost::headers imrl_warnings)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${legacy_fixture_dir}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
  # The version script imrl_add_plugin links with (written by the conformance tests' CMakeLists).
  target_link_options(${target} PRIVATE -Wl,--no-undefined -Wl,--version-script=${CMAKE_BINARY_DIR}/imrl-plugin-exports.map)
  list(APPEND legacy_fixture_targets ${target})
  string(TOUPPER ${name} upper)
  add_dependencies(loader_tests ${target})
  target_compile_definitions(loader_tests PRIVATE FIXTURE_${upper}="$<TARGET_FILE:${target}>")
endforeach()
target_sources(loader_tests PRIVATE legacy_test.cpp)
target_link_libraries(loader_tests PRIVATE imrl::runtime)

# The same plugins run by the host through a manifest, and through the conformance suite.
add_test(NAME loader.legacy_manifest
         COMMAND imrl run ${CMAKE_CURRENT_SOURCE_DIR}/data/legacy.json --out ${CMAKE_CURRENT_BINARY_DIR}/legacy-run --force
                 --no-plot)
foreach(name legacy_world legacy_learner legacy_signal)
  add_test(NAME loader.legacy_check_${name} COMMAND imrl check ${legacy_fixture_dir}/${name}.so)
endforeach()
set_tests_properties(loader.legacy_manifest PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=${legacy_fixture_dir}")
