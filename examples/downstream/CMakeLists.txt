# A separate project that uses an installed moth the way users do. CI installs moth to a
# temporary prefix and builds this with -DCMAKE_PREFIX_PATH=<prefix>.
cmake_minimum_required(VERSION 3.20)
project(moth_downstream LANGUAGES CXX)

find_package(moth 0.1 REQUIRED COMPONENTS core)

add_executable(moth_downstream main.cpp)
target_link_libraries(moth_downstream PRIVATE moth::core)

# The adapters, when the installed moth has them: checks that their find_dependency calls work.
option(MOTH_DOWNSTREAM_ADAPTERS "Also build against moth::pcl and moth::opencv" ON)
if(MOTH_DOWNSTREAM_ADAPTERS)
  find_package(moth 0.1 REQUIRED COMPONENTS pcl opencv tools)
  add_executable(moth_downstream_adapters adapters.cpp)
  target_link_libraries(moth_downstream_adapters PRIVATE moth::pcl moth::opencv moth::tools)
endif()
