# Builds the `omnindt` executable for the board described in default.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/default.cmake)
set(_decls "")
set(_calls "")
set(_libs "")
foreach(_m ${OMNINDT_BOARD_MODULES})
  if(_m IN_LIST OMNINDT_SKIP)
    message(WARNING "board ${OMNINDT_BOARD_NAME}: module '${_m}' left out (OMNINDT_SKIP)")
    continue()
  endif()
  if(NOT TARGET module_${_m})
    message(FATAL_ERROR "board ${OMNINDT_BOARD_NAME}: module '${_m}' has no modules/${_m}/CMakeLists.txt")
  endif()
  string(APPEND _decls "void register_module_${_m}(platform::ModuleRegistry &, platform::Shell &);\n")
  string(APPEND _calls "  register_module_${_m}(registry, shell);\n")
  list(APPEND _libs module_${_m})
endforeach()
set(_main ${CMAKE_CURRENT_BINARY_DIR}/board_main.cpp)
file(CONFIGURE OUTPUT ${_main} CONTENT "// Generated from boards/${OMNINDT_BOARD_NAME}/default.cmake. Do not edit.
#include \"image/image.hpp\"

${_decls}
namespace {
void register_board_modules(platform::ModuleRegistry &registry, platform::Shell &shell) {
${_calls}}
}  // namespace

int main(int argc, char **argv) {
  const omnindt::BoardDescription board{\"${OMNINDT_BOARD_NAME}\", ${OMNINDT_BOARD_DEFAULT_AIRFRAME}, ${OMNINDT_BOARD_LOCKSTEP}, register_board_modules};
  return omnindt::image_main(argc, argv, board);
}
")
add_executable(omnindt ${_main})
target_link_libraries(omnindt PRIVATE omnindt_image ${_libs})
set_target_properties(omnindt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
