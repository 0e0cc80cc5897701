# imrl/python-v1 embeds the interpreter the project was configured with (see the top CMakeLists).
if(NOT IMRL_WITH_PYTHON)
  return()
endif()
imrl_add_plugin(NAME python KIND motivation ENTRY entry.cpp SOURCES python_signal.cpp interpreter.cpp
                LIBRARIES pybind11::embed
                CHECK_PARAMS "{\"module\": \"${PROJECT_SOURCE_DIR}/examples/python/count_novelty.py\", \"class\": \"CountNovelty\"}")
target_compile_definitions(imrl_python_impl PRIVATE IMRL_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
# The plugin registers Python types whose code must outlive any unloading of the library: the
# interpreter, never finalized, may call them until the process ends.
target_link_options(imrl_python PRIVATE -Wl,-z,nodelete)
# Under the sanitizers the suite's leak check counts what the embedded interpreter, never finalized,
# keeps for itself (its caches, pybind11's type registry) as the plugin's growth: its result there
# says nothing about our code, so the Python signal's conformance test runs in the other builds
# only, as the Python package's own tests do (tests/python/CMakeLists.txt).
if(TEST python.conformance AND CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set_tests_properties(python.conformance PROPERTIES DISABLED TRUE)
endif()
