# Every third-party dependency is found here, and only here. Each is exposed as a namespaced
# target `uamp::dep::<name>`; modules link them PRIVATE unless a public header needs the type.
# Versions are those of Debian 12 (see README, "Dependencies").

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# --- OMPL 1.5.2: the config sets variables only. OMPL_LIBRARIES also names unversioned Boost
# libraries; we wrap just libompl.so in our own imported target and add Boost's targets ourselves.
find_package(ompl 1.5 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS serialization filesystem system)
list(GET OMPL_LIBRARIES 0 _uamp_ompl_library)
add_library(uamp_dep_ompl INTERFACE)
target_include_directories(uamp_dep_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(uamp_dep_ompl INTERFACE ${_uamp_ompl_library} Boost::serialization
                      Boost::filesystem Boost::system Eigen3::Eigen)
add_library(uamp::dep::ompl ALIAS uamp_dep_ompl)

# --- FCL 0.7: target `fcl`, no namespace.
find_package(fcl 0.7 REQUIRED)
add_library(uamp_dep_fcl INTERFACE)
target_link_libraries(uamp_dep_fcl INTERFACE fcl)
add_library(uamp::dep::fcl ALIAS uamp_dep_fcl)

# --- NLopt 2.7: two configs share the name; ask for the C++ one explicitly.
find_package(NLopt 2.7 REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
if(NOT TARGET NLopt::nlopt_cxx)
  find_package(NLopt 2.7 REQUIRED CONFIG)
endif()
add_library(uamp_dep_nlopt INTERFACE)
if(TARGET NLopt::nlopt_cxx)
  target_link_libraries(uamp_dep_nlopt INTERFACE NLopt::nlopt_cxx)
else()
  target_link_libraries(uamp_dep_nlopt INTERFACE NLopt::nlopt)
endif()
add_library(uamp::dep::nlopt ALIAS uamp_dep_nlopt)

# --- urdfdom 3.0: no version file, so no version request.
find_package(urdfdom REQUIRED)
add_library(uamp_dep_urdfdom INTERFACE)
target_link_libraries(uamp_dep_urdfdom INTERFACE urdfdom::urdfdom_model)
add_library(uamp::dep::urdfdom ALIAS uamp_dep_urdfdom)

# --- ODE 0.16 (double precision): pkg-config only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode>=0.16)
add_library(uamp_dep_ode INTERFACE)
target_link_libraries(uamp_dep_ode INTERFACE PkgConfig::ODE)
add_library(uamp::dep::ode ALIAS uamp_dep_ode)

# --- Well-kept helpers.
find_package(assimp REQUIRED)
add_library(uamp_dep_assimp INTERFACE)
if(TARGET assimp::assimp)
  target_link_libraries(uamp_dep_assimp INTERFACE assimp::assimp)
else()
  target_link_libraries(uamp_dep_assimp INTERFACE ${ASSIMP_LIBRARIES})
endif()
add_library(uamp::dep::assimp ALIAS uamp_dep_assimp)

find_package(Qhull REQUIRED)
add_library(uamp_dep_qhull INTERFACE)
target_link_libraries(uamp_dep_qhull INTERFACE Qhull::qhull_r)
add_library(uamp::dep::qhull ALIAS uamp_dep_qhull)

# tinyxml2 reads the uamp extension elements of URDF files (urdfdom drops unknown elements).
# Guarded: more than one module may ask for it.
if(NOT TARGET uamp_dep_tinyxml2)
  pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
  add_library(uamp_dep_tinyxml2 INTERFACE)
  target_link_libraries(uamp_dep_tinyxml2 INTERFACE PkgConfig::TINYXML2)
  add_library(uamp::dep::tinyxml2 ALIAS uamp_dep_tinyxml2)
endif()

find_package(orocos_kdl REQUIRED)
add_library(uamp_dep_kdl INTERFACE)
target_include_directories(uamp_dep_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(uamp_dep_kdl INTERFACE ${orocos_kdl_LIBRARIES})
add_library(uamp::dep::kdl ALIAS uamp_dep_kdl)

find_package(nlohmann_json 3.11 REQUIRED)
add_library(uamp_dep_json INTERFACE)
target_link_libraries(uamp_dep_json INTERFACE nlohmann_json::nlohmann_json)
add_library(uamp::dep::json ALIAS uamp_dep_json)

# Standalone Asio is header-only and ships no CMake config.
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(uamp_dep_asio INTERFACE)
target_include_directories(uamp_dep_asio SYSTEM INTERFACE ${ASIO_INCLUDE_DIR})
target_compile_definitions(uamp_dep_asio INTERFACE ASIO_STANDALONE ASIO_NO_DEPRECATED)
target_link_libraries(uamp_dep_asio INTERFACE Threads::Threads)
add_library(uamp::dep::asio ALIAS uamp_dep_asio)

find_package(CLI11 REQUIRED)
add_library(uamp_dep_cli11 INTERFACE)
target_link_libraries(uamp_dep_cli11 INTERFACE CLI11::CLI11)
add_library(uamp::dep::cli11 ALIAS uamp_dep_cli11)

if(UAMP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(UAMP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
