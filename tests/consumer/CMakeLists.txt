# A project that uses the installed softpinch package, as README's "Library use" shows:
# find_package(softpinch), then the five libraries. Built and run by the CTest test
# consumer_project (tests/consumer/run.cmake) against a fresh install of the build tree.
cmake_minimum_required(VERSION 3.25)
project(softpinch_consumer LANGUAGES CXX)

find_package(softpinch 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE softpinch::core softpinch::analysis softpinch::io softpinch::studies softpinch::app)
