cmake_minimum_required(VERSION 3.25)
project(out_of_tree_motivation LANGUAGES CXX)

# The installed imrl package; point CMAKE_PREFIX_PATH at the prefix it was installed to.
find_package(imrl 0.1 REQUIRED)
enable_testing()

# Builds imrl_event_state_novelty.so and registers its conformance test (`imrl check` on it) with CTest.
imrl_add_plugin(NAME event_state_novelty KIND motivation ENTRY event_state_novelty.cpp)
