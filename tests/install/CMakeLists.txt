# A project outside avdet that finds the installed package and links it:
# the check that `cmake --install` gives a usable find_package(avdet).
cmake_minimum_required(VERSION 3.25)
project(avdet_consumer LANGUAGES CXX)
find_package(avdet 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE avdet::avdet)
