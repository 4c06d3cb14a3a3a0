# The GL context backends, one option each: SYLVA_WITH_GLFW (the window),
# SYLVA_WITH_EGL and SYLVA_WITH_OSMESA (headless). AUTO, the default,
# builds a backend when its package is found and leaves it out, saying so,
# when not; ON fails the configure when the package is missing; OFF leaves
# it out. AUTO is looked at again at every configure, so installing a
# package later is enough. A backend left out still compiles in render/
# (render/context_*.c), where its entry points fail with a message.
#
# Sets SYLVA_HAVE_<NAME> (0 or 1) and SYLVA_BACKEND_LINKS (what render
# links privately).

set(SYLVA_BACKEND_LINKS)

# sylva_backend(NAME found target "what to install")
function(sylva_backend name found target package)
  set(opt SYLVA_WITH_${name})
  set_property(CACHE ${opt} PROPERTY STRINGS AUTO ON OFF)
  string(TOUPPER "${${opt}}" want)
  if(want STREQUAL "AUTO")
    if(found)
      set(have 1)
    else()
      set(have 0)
      message(STATUS "sylva: ${package} not found: building without it (${opt}=OFF)")
    endif()
  elseif(${opt})
    if(NOT found)
      message(FATAL_ERROR "sylva: ${opt}=${${opt}} but ${package} was not found; "
                          "install it or configure with -D${opt}=OFF")
    endif()
    set(have 1)
  else()
    set(have 0)
  endif()
  set(SYLVA_HAVE_${name} ${have} PARENT_SCOPE)
  if(have)
    set(SYLVA_BACKEND_LINKS ${SYLVA_BACKEND_LINKS} ${target} PARENT_SCOPE)
  endif()
endfunction()

# Only looked for when wanted, so OFF needs none of it installed.
if(SYLVA_WITH_GLFW) # AUTO or ON
  find_package(glfw3 3.3 QUIET)
endif()
sylva_backend(GLFW "${glfw3_FOUND}" glfw "GLFW 3.3 (Debian: libglfw3-dev)")

if(SYLVA_WITH_EGL) # AUTO or ON
  pkg_check_modules(EGL QUIET IMPORTED_TARGET egl)
endif()
sylva_backend(EGL "${EGL_FOUND}" PkgConfig::EGL "EGL (pkg-config egl; Debian: libegl-dev)")

if(SYLVA_WITH_OSMESA) # AUTO or ON
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
sylva_backend(OSMESA "${OSMESA_FOUND}" PkgConfig::OSMESA "OSMesa (pkg-config osmesa; Debian: libosmesa6-dev)")
