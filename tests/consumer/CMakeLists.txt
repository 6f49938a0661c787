# A project outside the vo tree: it finds the INSTALLED vo with find_package.
cmake_minimum_required(VERSION 3.25)
project(vo_consumer LANGUAGES CXX)
find_package(vo 0.1 REQUIRED)
add_executable(vo_consumer main.cpp)
target_link_libraries(vo_consumer PRIVATE vo::vo)
