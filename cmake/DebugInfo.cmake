# Debug information stored zlib-compressed (-gz, for the assembler and the linker): with -g and
# the static module libraries linked into ~70 test and tool binaries, uncompressed debug sections
# made a build directory ~5 GB (bin/uamp alone 225 MB, 61 MB compressed). gdb, valgrind, perf and
# the sanitizers' symbolizers read compressed sections. Off: -DUAMP_COMPRESS_DEBUG_INFO=OFF.
option(UAMP_COMPRESS_DEBUG_INFO "Store debug information zlib-compressed (-gz)" ON)
if(UAMP_COMPRESS_DEBUG_INFO)
  include(CheckCXXCompilerFlag)
  include(CheckLinkerFlag)
  check_cxx_compiler_flag(-gz UAMP_CXX_HAS_GZ)
  check_linker_flag(CXX -gz UAMP_LINKER_HAS_GZ)
  if(UAMP_CXX_HAS_GZ AND UAMP_LINKER_HAS_GZ)
    add_compile_options(-gz)
    add_link_options(-gz)
  else()
    message(STATUS "uamp: the toolchain has no -gz; debug information stays uncompressed")
  endif()
endif()
