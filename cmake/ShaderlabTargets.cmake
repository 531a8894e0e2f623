# ShaderlabTargets.cmake: how a target of this project gets its build flags, its
# namespaced name and its install rules, in one place. A new library is
#
#   add_library(metrics ${METRICS_SOURCES})
#   shaderlab_library(metrics)          # ShaderlabRaster::metrics, installed, exported
#   target_link_libraries(metrics PUBLIC textures ...)
#
# and an executable shaderlab_executable(name [INSTALL]). Libraries are registered in
# the order of these calls, which must be a dependency order (lower libraries first,
# as the add_subdirectory() calls are): the pkg-config file links them in reverse.
include_guard(GLOBAL)
include(GNUInstallDirs)

# Public headers go to <prefix>/include/shaderlab/<library>/...; consumers' include
# directory is <prefix>/include/shaderlab, so #include "raster/pipeline.h" is unchanged.
set(SHADERLAB_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/shaderlab")
set(SHADERLAB_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/ShaderlabRaster")
set(SHADERLAB_EXPORT ShaderlabRasterTargets)

# shaderlab_export(target [EXPORT_NAME name]): ShaderlabRaster::<name> in the build tree
# (ALIAS) and, with RASTER_INSTALL, in the installed package (install(EXPORT)).
function(shaderlab_export target)
  cmake_parse_arguments(ARG "" "EXPORT_NAME" "" ${ARGN})
  if(NOT ARG_EXPORT_NAME)
    set(ARG_EXPORT_NAME ${target})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_EXPORT_NAME})
  add_library(ShaderlabRaster::${ARG_EXPORT_NAME} ALIAS ${target})
  if(RASTER_INSTALL)
    install(TARGETS ${target} EXPORT ${SHADERLAB_EXPORT}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# shaderlab_library(target [INCLUDE_DIRS dir...]): one of our libraries, its public
# headers in <folder>/include/<target>/ (or under each of INCLUDE_DIRS, relative to the
# folder; an INTERFACE library: headers only). Builds with the project's warnings (raster_build_flags, private: they do
# not reach consumers), needs C++20 of its consumers, is installed as
# lib/libshaderlab-<target>.a with its headers and exported as ShaderlabRaster::<target>.
function(shaderlab_library target)
  cmake_parse_arguments(ARG "" "" "INCLUDE_DIRS" ${ARGN})
  if(NOT ARG_INCLUDE_DIRS)
    set(ARG_INCLUDE_DIRS include)
  endif()
  # A header-only library (add_library(name INTERFACE), e.g. lanes): its usage
  # requirements only, no archive to build, install or link.
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    set(scope INTERFACE)
  else()
    set(scope PUBLIC)
    set_target_properties(${target} PROPERTIES OUTPUT_NAME shaderlab-${target})
  endif()
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${dir}>)
  endforeach()
  target_include_directories(${target} ${scope} $<INSTALL_INTERFACE:${SHADERLAB_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} ${scope} cxx_std_20)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:raster_build_flags>)
    set_property(GLOBAL APPEND PROPERTY SHADERLAB_LIBRARIES ${target})
  endif()
  shaderlab_export(${target})
  if(RASTER_INSTALL)
    foreach(dir IN LISTS ARG_INCLUDE_DIRS)
      install(DIRECTORY ${dir}/ DESTINATION ${SHADERLAB_INSTALL_INCLUDEDIR})
    endforeach()
  endif()
endfunction()

# shaderlab_executable(target [INSTALL]): one of our programs (tools, tests,
# benchmarks), built with the project's warnings and sanitizers; INSTALL puts it in bin/.
function(shaderlab_executable target)
  cmake_parse_arguments(ARG "INSTALL" "" "" ${ARGN})
  target_link_libraries(${target} PRIVATE raster_build_flags)
  if(ARG_INSTALL AND RASTER_INSTALL)
    install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# shaderlab_install_package(): after every library is declared: the CMake package
# (ShaderlabRasterConfig.cmake, its version file, the exported targets) and the
# pkg-config file shaderlab-raster.pc.
function(shaderlab_install_package)
  if(NOT RASTER_INSTALL)
    return()
  endif()
  include(CMakePackageConfigHelpers)
  list(JOIN RASTER_ISA_FLAGS " " RASTER_ISA_FLAGS_TEXT)
  install(EXPORT ${SHADERLAB_EXPORT} NAMESPACE ShaderlabRaster:: DESTINATION ${SHADERLAB_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ShaderlabRasterConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/ShaderlabRasterConfig.cmake
                                INSTALL_DESTINATION ${SHADERLAB_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/ShaderlabRasterConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/ShaderlabRasterConfig.cmake
                ${PROJECT_BINARY_DIR}/ShaderlabRasterConfigVersion.cmake
          DESTINATION ${SHADERLAB_INSTALL_CMAKEDIR})

  # pkg-config: the libraries in reverse registration order (a static library before
  # the ones it uses), then the dependencies through Requires (their -l after ours).
  get_property(libs GLOBAL PROPERTY SHADERLAB_LIBRARIES)
  list(REVERSE libs)
  set(PC_LIBS "")
  foreach(lib IN LISTS libs)
    string(APPEND PC_LIBS " -lshaderlab-${lib}")
  endforeach()
  # The ISA flags and the packet width, as the CMake targets carry them.
  list(JOIN RASTER_ISA_FLAGS " " PC_ISA_FLAGS)
  # Relocatable: the prefix is found from the .pc file's own place (cmake --install
  # --prefix chooses it after configuring).
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
    set(PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  else()
    file(RELATIVE_PATH rel "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
    string(REGEX REPLACE "/$" "" rel "${rel}")
    set(PC_PREFIX "\${pcfiledir}/${rel}")
  endif()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/shaderlab-raster.pc.in ${PROJECT_BINARY_DIR}/shaderlab-raster.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/shaderlab-raster.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endfunction()

# shaderlab_lanes_copy(lanes TARGETS lib... EXECUTABLES exe...): copies of our
# libraries and programs compiled at another packet width (RASTER_LANES=<lanes>),
# named <target>_l<lanes> (libraries) and <exe>-<lanes> (programs), built with the
# default targets but neither installed nor exported: the same sources, include
# directories, definitions and links as the originals, every link to one of the
# copied libraries (of this or an earlier call; lanes and raster_simd too) going to
# its copy. Other libraries are linked as they are, so they must not depend on the
# width (metrics: its lanes are a fixed 8). The lanes_same_bytes test renders with
# both widths.
function(shaderlab_lanes_copy lanes)
  cmake_parse_arguments(ARG "" "" "TARGETS;EXECUTABLES" ${ARGN})
  set(sfx _l${lanes})
  if(NOT TARGET raster_simd${sfx})
    add_library(raster_simd${sfx} INTERFACE)
    target_compile_options(raster_simd${sfx} INTERFACE ${RASTER_ISA_FLAGS})
    target_compile_definitions(raster_simd${sfx} INTERFACE "RASTER_LANES=${lanes}")
    # GCC 12's AVX-512 intrinsics warn of their own `__Y = __Y` (GCC bug 105593)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(raster_simd${sfx} INTERFACE -Wno-uninitialized -Wno-maybe-uninitialized)
    endif()
    target_link_libraries(raster_simd${sfx} INTERFACE raster_xsimd_headers)
    add_library(lanes${sfx} INTERFACE)
    target_include_directories(lanes${sfx} INTERFACE ${PROJECT_SOURCE_DIR}/lanes/include)
    target_compile_features(lanes${sfx} INTERFACE cxx_std_20)
    target_link_libraries(lanes${sfx} INTERFACE raster_simd${sfx})
  endif()
  foreach(t IN LISTS ARG_TARGETS ARG_EXECUTABLES)
    get_target_property(srcs ${t} SOURCES)
    get_target_property(dir ${t} SOURCE_DIR)
    set(abs "")
    foreach(f IN LISTS srcs)
      if(IS_ABSOLUTE "${f}")
        list(APPEND abs "${f}")
      else()
        list(APPEND abs "${dir}/${f}")
      endif()
    endforeach()
    if(t IN_LIST ARG_TARGETS)
      set(copy ${t}${sfx})
      add_library(${copy} STATIC ${abs})
    else()
      set(copy ${t}-${lanes})
      add_executable(${copy} ${abs})
    endif()
    get_target_property(incs ${t} INCLUDE_DIRECTORIES)
    if(NOT incs)
      set(incs "")
    endif()
    foreach(i IN LISTS incs)
      if(i MATCHES "^\\$<" OR i MATCHES "^${PROJECT_SOURCE_DIR}/")
        target_include_directories(${copy} PUBLIC "${i}")
      else()
        target_include_directories(${copy} SYSTEM PUBLIC "${i}")  # third-party headers
      endif()
    endforeach()
    get_target_property(defs ${t} COMPILE_DEFINITIONS)
    if(defs)
      target_compile_definitions(${copy} PRIVATE ${defs})
    endif()
    get_target_property(libs ${t} LINK_LIBRARIES)
    if(NOT libs)
      set(libs "")
    endif()
    foreach(l IN LISTS libs)
      if(TARGET ${l}${sfx})  # a copied library (of this or an earlier call)
        target_link_libraries(${copy} PUBLIC ${l}${sfx})
      else()
        target_link_libraries(${copy} PUBLIC ${l})
      endif()
    endforeach()
    target_compile_features(${copy} PUBLIC cxx_std_20)
  endforeach()
endfunction()
