# Example sensor-model plugins (docs/PLUGINS.md), built as part of uniat:
# each library lands under <build>/plugins/<name>/. Every plugin folder is
# also a standalone CMake project built against the installed uniat.
add_subdirectory(fisheye)
