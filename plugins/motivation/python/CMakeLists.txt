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
# Under the sanitizers: the interpreter is never finalized, so what Python (and pybind11's
# registry) allocated for itself is still held at exit; it is theirs, not a leak of ours. Python
# allocates with malloc there (PYTHONMALLOC), so that LeakSanitizer sees every pointer it holds.
if(TEST python.conformance AND CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set_property(TEST python.conformance APPEND PROPERTY ENVIRONMENT PYTHONMALLOC=malloc
               "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tests/lsan.supp")
endif()
