# Dependencies come from Debian packages (scripts/bootstrap.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Spectra is header-only; Debian ships no CMake config in every version.
find_package(Spectra QUIET CONFIG)
if(NOT TARGET Spectra::Spectra)
  find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)
  add_library(Spectra::Spectra INTERFACE IMPORTED)
  set_target_properties(Spectra::Spectra PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${SPECTRA_INCLUDE_DIR})
endif()

find_package(HDF5 REQUIRED COMPONENTS C)  # CMake >= 3.19 provides hdf5::hdf5
set(SNAPROM_HDF5_TARGET hdf5::hdf5)

# Distributed fits (issue 15): MPI's C interface (OpenMPI from openmpi-bin + libopenmpi-dev). The
# option defaults to ON when MPI is found; the serial HDF5 library stays in use (each rank reads its
# own hyperslab of every run, io/dataset_reader.h readStateRows).
find_package(MPI QUIET COMPONENTS C)
if(NOT DEFINED SNAPROM_WITH_MPI)
  set(_snaprom_mpi_default ${MPI_C_FOUND})
else()
  set(_snaprom_mpi_default ${SNAPROM_WITH_MPI})
endif()
option(SNAPROM_WITH_MPI "Distributed fits over MPI (ON when MPI is found)" ${_snaprom_mpi_default})
set(SNAPROM_MPI_TARGET "")
if(SNAPROM_WITH_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "SNAPROM_WITH_MPI=ON but MPI was not found (apt-get install openmpi-bin libopenmpi-dev)")
  endif()
  set(SNAPROM_MPI_TARGET MPI::MPI_C)
  message(STATUS "snaprom: distributed fits over MPI (${MPI_C_LIBRARIES})")
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
set(SNAPROM_MATIO_TARGET PkgConfig::MATIO)

find_package(Ceres REQUIRED)
find_package(CLI11 QUIET CONFIG)
if(NOT TARGET CLI11::CLI11)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${CLI11_INCLUDE_DIR})
endif()

set(SNAPROM_BLAS_LIBS "")
if(SNAPROM_USE_BLAS)
  set(BLA_VENDOR OpenBLAS)
  find_package(BLAS)
  find_package(LAPACK)
  find_library(LAPACKE_LIB lapacke)
  if(BLAS_FOUND AND LAPACK_FOUND AND LAPACKE_LIB)
    set(SNAPROM_BLAS_LIBS ${LAPACKE_LIB} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
    message(STATUS "snaprom: Eigen will use OpenBLAS + LAPACKE")
  else()
    message(STATUS "snaprom: OpenBLAS/LAPACKE not found, Eigen's own kernels only")
    set(SNAPROM_USE_BLAS OFF)
  endif()
endif()
