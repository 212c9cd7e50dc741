# A downstream project using the installed library (built by tests/consumer/run_consumer_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(janssen_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Janssen CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE janssen::core janssen::estimation janssen::md)
add_executable(silo_consumer silo_consumer.cpp)
target_link_libraries(silo_consumer PRIVATE janssen::silo)
