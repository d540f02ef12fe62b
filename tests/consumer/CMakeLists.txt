# A project outside Poise that uses its statics library through the installed CMake package:
#   cmake -S tests/consumer -B <dir> -DCMAKE_PREFIX_PATH=<Poise's install prefix>
cmake_minimum_required(VERSION 3.25)
project(PoiseConsumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Poise 0.1 REQUIRED)
add_executable(poise_consumer main.cpp)
target_link_libraries(poise_consumer PRIVATE Poise::core)
