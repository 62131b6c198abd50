# A program outside the georient tree that uses the installed package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/path/to/georient/prefix
#   cmake --build build-consumer && build-consumer/georient_consumer
cmake_minimum_required(VERSION 3.16)
project(georient_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(georient 0.1 CONFIG REQUIRED)

add_executable(georient_consumer main.cpp)
target_link_libraries(georient_consumer PRIVATE georient::georient)
