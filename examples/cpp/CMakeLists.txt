# A C++ host of vp4d, built against the installed package:
#   bindings/install.sh --prefix /tmp/vp4d
#   cmake -S examples/cpp -B build -DCMAKE_PREFIX_PATH=/tmp/vp4d && cmake --build build
#   build/vp4d_plan examples/scenarios/split.yaml
cmake_minimum_required(VERSION 3.16)
project(vp4d_example CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(vp4d 0.5 CONFIG REQUIRED)
add_executable(vp4d_plan main.cpp)
target_link_libraries(vp4d_plan PRIVATE vp4d::vp4d)
set_target_properties(vp4d_plan PROPERTIES BUILD_RPATH "${vp4d_DIR}/../..")
