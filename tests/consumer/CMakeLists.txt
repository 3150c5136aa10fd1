# A project outside coordkit that uses the installed package, as a user would.
cmake_minimum_required(VERSION 3.22)
project(coordkit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(coordkit REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE coordkit::coordkit)
