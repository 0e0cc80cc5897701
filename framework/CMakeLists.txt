# imrl_sdk: the header-only SDK that plugins build against (framework/include/imrl).
add_library(imrl_sdk INTERFACE)
add_library(imrl::sdk ALIAS imrl_sdk)
set_target_properties(imrl_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(imrl_sdk INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(imrl_sdk INTERFACE cxx_std_20)
target_compile_definitions(imrl_sdk INTERFACE BOOST_DLL_USE_STD_FS)
target_link_libraries(imrl_sdk INTERFACE nlohmann_json::nlohmann_json Boost::headers)
install(DIRECTORY include/imrl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# imrl::nn: the small networks on Eigen (include/imrl/nn), header-only; a plugin that uses them
# links this instead of imrl::sdk, so the others do not depend on Eigen.
add_library(imrl_nn INTERFACE)
add_library(imrl::nn ALIAS imrl_nn)
set_target_properties(imrl_nn PROPERTIES EXPORT_NAME nn)
target_link_libraries(imrl_nn INTERFACE imrl_sdk Eigen3::Eigen)
# Eigen's fast float square root starts from the CPU's reciprocal-square-root estimate, whose bits
# differ between processor makers: with it, the same seed would train a different network on
# another node of a cluster. The exact square root gives the same bits on every x86-64.
target_compile_definitions(imrl_nn INTERFACE EIGEN_FAST_MATH=0)
# std::sqrt need not set errno, so that plain loops over it vectorise (the optimiser's step).
target_compile_options(imrl_nn INTERFACE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-fno-math-errno>)

add_subdirectory(runtime)
