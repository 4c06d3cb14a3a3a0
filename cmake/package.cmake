# The installable library, from the module archives (included by the top
# CMakeLists.txt once the modules are defined):
#   sylva_shared   libsylva.so.<version> (SONAME libsylva.so.0): every module
#                  whole, its private dependencies linked in, only the public
#                  names exported (cmake/sylva.map); alias sylva::sylva
#   sylva_static   libsylva.a: every module object in one archive
#   sylva_headers  include/sylva/ in the build tree, as installed: one header
#                  per module and the umbrella sylva.h (SYLVA_INCLUDE_DIR)
# and the install rules: headers, both libraries, lib/cmake/sylva/ and
# lib/pkgconfig/sylva.pc, both relocatable.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SYLVA_MODULES core terrain wind vegetation scene render)

# ---- include/sylva/ -------------------------------------------------------
set(SYLVA_INCLUDE_DIR ${CMAKE_BINARY_DIR}/include)
set(_sylva_headers)
foreach(m IN LISTS SYLVA_MODULES)
  set(out ${SYLVA_INCLUDE_DIR}/sylva/${m}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/${m}/${m}.h -DOUT=${out}
            -P ${CMAKE_SOURCE_DIR}/cmake/public_header.cmake
    DEPENDS ${CMAKE_SOURCE_DIR}/${m}/${m}.h ${CMAKE_SOURCE_DIR}/cmake/public_header.cmake
    COMMENT "Generating include/sylva/${m}.h" VERBATIM)
  list(APPEND _sylva_headers ${out})
endforeach()
configure_file(${CMAKE_SOURCE_DIR}/cmake/sylva.h.in ${SYLVA_INCLUDE_DIR}/sylva/sylva.h @ONLY)
list(APPEND _sylva_headers ${SYLVA_INCLUDE_DIR}/sylva/sylva.h)
add_custom_target(sylva_headers ALL DEPENDS ${_sylva_headers})

# ---- libsylva.so ----------------------------------------------------------
# Sanitizer builds make it too (instrumented, it links the sanitizer
# runtimes); only the install test, which builds uninstrumented programs
# against it, is left out there (tests/CMakeLists.txt).
set(_sylva_map ${CMAKE_SOURCE_DIR}/cmake/sylva.map)
add_library(sylva_shared SHARED ${CMAKE_SOURCE_DIR}/cmake/shared_library.c)
add_library(sylva::sylva ALIAS sylva_shared)
# Each module once, whole, users before what they use: so no archive
# needs to come again on the link line (twice whole is twice defined). The
# modules name each other too (terrain links core...): whole there as well.
set(_sylva_modules render,scene,vegetation,wind,terrain,core)
target_link_libraries(sylva_shared PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${_sylva_modules}>")
set_property(TARGET sylva_shared PROPERTY LINK_LIBRARY_OVERRIDE "WHOLE_ARCHIVE,${_sylva_modules}")
# Nothing left undefined, and no library needed that nothing calls (cglm
# is used header-only).
target_link_options(sylva_shared PRIVATE "LINKER:--version-script=${_sylva_map}" "LINKER:--no-undefined"
                    "LINKER:--as-needed")
target_include_directories(sylva_shared INTERFACE $<BUILD_INTERFACE:${SYLVA_INCLUDE_DIR}>)
set_target_properties(sylva_shared PROPERTIES
  OUTPUT_NAME sylva VERSION ${PROJECT_VERSION} SOVERSION 0 LINK_DEPENDS ${_sylva_map})
add_dependencies(sylva_shared sylva_headers)

# ---- libsylva.a -----------------------------------------------------------
# An ar MRI script naming the module archives, run at build time.
set(_sylva_a ${CMAKE_BINARY_DIR}/libsylva.a)
set(_sylva_mri "CREATE ${_sylva_a}.tmp\n")
foreach(m IN LISTS SYLVA_MODULES)
  string(APPEND _sylva_mri "ADDLIB $<TARGET_FILE:${m}>\n")
endforeach()
string(APPEND _sylva_mri "SAVE\nEND\n")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/generated/libsylva.mri CONTENT "${_sylva_mri}")
add_custom_command(
  OUTPUT ${_sylva_a}
  COMMAND ${CMAKE_COMMAND} -DAR=${CMAKE_AR} -DRANLIB=${CMAKE_RANLIB}
          -DMRI=${CMAKE_BINARY_DIR}/generated/libsylva.mri -DOUT=${_sylva_a}
          -P ${CMAKE_SOURCE_DIR}/cmake/merge_archives.cmake
  DEPENDS ${SYLVA_MODULES} ${CMAKE_BINARY_DIR}/generated/libsylva.mri
          ${CMAKE_SOURCE_DIR}/cmake/merge_archives.cmake
  COMMENT "Merging the module archives into libsylva.a" VERBATIM)
add_custom_target(sylva_static ALL DEPENDS ${_sylva_a})

# ---- what users of the static library link besides ------------------------
# pkg-config: packages with a .pc file go to Requires.private, the rest to
# Libs.private (as -l flags made from the libraries CMake found).
set(SYLVA_PC_REQUIRES_PRIVATE assimp inih libturbojpeg)
if(SYLVA_HAVE_GLFW)
  list(APPEND SYLVA_PC_REQUIRES_PRIVATE glfw3)
endif()
if(SYLVA_HAVE_EGL)
  list(APPEND SYLVA_PC_REQUIRES_PRIVATE egl)
endif()
if(SYLVA_HAVE_OSMESA)
  list(APPEND SYLVA_PC_REQUIRES_PRIVATE osmesa)
endif()
list(JOIN SYLVA_PC_REQUIRES_PRIVATE " " SYLVA_PC_REQUIRES_PRIVATE)
set(SYLVA_PC_LIBS_PRIVATE)
foreach(t embree meshoptimizer::meshoptimizer)
  get_target_property(loc ${t} LOCATION)
  get_filename_component(dir "${loc}" DIRECTORY)
  get_filename_component(file "${loc}" NAME)
  if(NOT file MATCHES "^lib([^/]+)\\.(so|a)(\\.[0-9.]+)?$")
    message(FATAL_ERROR "sylva.pc: cannot name ${t}'s library ${loc} as -l")
  endif()
  if(NOT dir IN_LIST CMAKE_C_IMPLICIT_LINK_DIRECTORIES)
    string(APPEND SYLVA_PC_LIBS_PRIVATE " -L${dir}")
  endif()
  string(APPEND SYLVA_PC_LIBS_PRIVATE " -l${CMAKE_MATCH_1}")
endforeach()
string(APPEND SYLVA_PC_LIBS_PRIVATE " -lm -pthread")
string(STRIP "${SYLVA_PC_LIBS_PRIVATE}" SYLVA_PC_LIBS_PRIVATE)

# sylva.pc finds its prefix from its own place when the install dirs are
# relative to the prefix (the default).
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(SYLVA_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH _up /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  set(SYLVA_PC_PREFIX "\${pcfiledir}/${_up}")
endif()
foreach(d LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
    set(SYLVA_PC_${d} "${CMAKE_INSTALL_${d}}")
  else()
    set(SYLVA_PC_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
  endif()
endforeach()
configure_file(${CMAKE_SOURCE_DIR}/cmake/sylva.pc.in ${CMAKE_BINARY_DIR}/generated/sylva.pc @ONLY)

# ---- the CMake package -----------------------------------------------------
set(SYLVA_SHARED_FILE ${CMAKE_SHARED_LIBRARY_PREFIX}sylva${CMAKE_SHARED_LIBRARY_SUFFIX}.${PROJECT_VERSION})
set(SYLVA_SONAME ${CMAKE_SHARED_LIBRARY_PREFIX}sylva${CMAKE_SHARED_LIBRARY_SUFFIX}.0)
set(SYLVA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sylva)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/sylvaConfig.cmake.in
  ${CMAKE_BINARY_DIR}/generated/sylvaConfig.cmake
  INSTALL_DESTINATION ${SYLVA_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a new minor version may change the API.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/generated/sylvaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)

# ---- install ---------------------------------------------------------------
install(FILES ${_sylva_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sylva)
install(TARGETS sylva_shared LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${_sylva_a} DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/sylvaConfig.cmake
              ${CMAKE_BINARY_DIR}/generated/sylvaConfigVersion.cmake
        DESTINATION ${SYLVA_CMAKE_DIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/sylva.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The configure's last word: what this build makes and where it installs.
function(sylva_summary)
  set(built)
  set(left_out)
  set(label_GLFW "GLFW window")
  set(label_EGL "EGL headless")
  set(label_OSMESA "OSMesa headless")
  foreach(b GLFW EGL OSMESA)
    if(SYLVA_HAVE_${b})
      list(APPEND built "${label_${b}}")
    else()
      list(APPEND left_out "${label_${b}} (SYLVA_WITH_${b}=OFF)")
    endif()
  endforeach()
  list(JOIN built ", " built)
  list(JOIN left_out ", " left_out)
  if(built STREQUAL "")
    set(built "none")
  endif()
  if(left_out STREQUAL "")
    set(left_out "none")
  endif()
  message(STATUS "sylva ${PROJECT_VERSION} (${CMAKE_BUILD_TYPE}):")
  message(STATUS "  backends built:    ${built}")
  message(STATUS "  backends left out: ${left_out}")
  message(STATUS "  libraries:         libsylva.so.${PROJECT_VERSION} (shared), libsylva.a (static)")
  message(STATUS "  install prefix:    ${CMAKE_INSTALL_PREFIX} (headers in ${CMAKE_INSTALL_INCLUDEDIR}/sylva, "
                 "libraries in ${CMAKE_INSTALL_LIBDIR})")
endfunction()
