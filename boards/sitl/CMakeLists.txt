# Builds the SITL board described in default.cmake: the module table as a library
# (omnindt_board_sitl, which the scenario tests and benchmarks boot too) and the `omnindt`
# executable. One list of modules for all of them.
include(${CMAKE_CURRENT_SOURCE_DIR}/default.cmake)
set(_decls "")
set(_calls "")
set(_libs "")
foreach(_m ${OMNINDT_BOARD_MODULES})
  if("modules/${_m}" IN_LIST OMNINDT_SKIP)
    message(WARNING "board ${OMNINDT_BOARD_NAME}: module '${_m}' left out (OMNINDT_SKIP)")
    continue()
  endif()
  if(NOT TARGET module_${_m})
    message(FATAL_ERROR "board ${OMNINDT_BOARD_NAME}: module '${_m}' is listed in boards/${OMNINDT_BOARD_NAME}/default.cmake but modules/${_m}/CMakeLists.txt defines no target module_${_m}")
  endif()
  string(APPEND _decls "void register_module_${_m}(platform::ModuleRegistry &, platform::Shell &);\n")
  string(APPEND _calls "  register_module_${_m}(registry, shell);\n")
  list(APPEND _libs module_${_m})
endforeach()
set(_table ${CMAKE_CURRENT_BINARY_DIR}/board_modules.cpp)
file(CONFIGURE OUTPUT ${_table} CONTENT "// Generated from boards/${OMNINDT_BOARD_NAME}/default.cmake. Do not edit.
#include \"sitl/board.hpp\"

${_decls}
namespace omnindt::boards {
namespace {
void register_board_modules(platform::ModuleRegistry &registry, platform::Shell &shell) {
${_calls}}
}  // namespace

const BoardDescription &sitl() {
  static const BoardDescription board{\"${OMNINDT_BOARD_NAME}\", ${OMNINDT_BOARD_DEFAULT_AIRFRAME}, ${OMNINDT_BOARD_LOCKSTEP}, register_board_modules};
  return board;
}
}  // namespace omnindt::boards
")
add_library(omnindt_board_sitl STATIC ${_table})
target_include_directories(omnindt_board_sitl PUBLIC ${PROJECT_SOURCE_DIR}/boards)
target_link_libraries(omnindt_board_sitl PUBLIC omnindt_image ${_libs})

set(_main ${CMAKE_CURRENT_BINARY_DIR}/board_main.cpp)
file(CONFIGURE OUTPUT ${_main} CONTENT "// Generated from boards/${OMNINDT_BOARD_NAME}/CMakeLists.txt. Do not edit.
#include \"sitl/board.hpp\"

int main(int argc, char **argv) { return omnindt::image_main(argc, argv, omnindt::boards::sitl()); }
")
add_executable(omnindt ${_main})
target_link_libraries(omnindt PRIVATE omnindt_board_sitl)
set_target_properties(omnindt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
