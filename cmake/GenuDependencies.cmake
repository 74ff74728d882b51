# Every dependency comes from a Debian 12 package (installed by setup.sh) through find_package.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(TBB 2021 CONFIG REQUIRED)
find_package(Ceres 2.1 CONFIG REQUIRED)
find_package(NLopt 2.7 CONFIG REQUIRED)
find_package(tomlplusplus 3.3 CONFIG REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(tinyxml2 9 CONFIG REQUIRED)
# HDF5 ships no CMake package config on Debian 12; CMake's own FindHDF5 module finds it.
find_package(HDF5 1.10 REQUIRED COMPONENTS C CXX)

if(GENU_BUILD_TESTS)
  find_package(GTest 1.12 CONFIG REQUIRED)
  # Debian's python3 (with python3-sympy and python3-h5py) runs the cross-check tests.
  find_program(GENU_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
endif()
if(GENU_BUILD_BENCHMARKS)
  find_package(benchmark 1.7 CONFIG REQUIRED)
endif()

# MPI (Debian's OpenMPI) for sweeps across processes: optional, on by default when found.
option(GENU_MPI "Build the MPI transport of genu sweep when MPI is found" ON)
set(GENU_WITH_MPI OFF)
if(GENU_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(GENU_WITH_MPI ON)
  endif()
endif()
message(STATUS "genu: MPI sweeps ${GENU_WITH_MPI}")
