# The snaprom command-line program. Each subcommand lives in its own cmd_<name>.cc and registers
# itself through SNAPROM_REGISTER_COMMAND (tools/command.h); no edit of this file is needed.
file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(snaprom_cli ${_src})
set_target_properties(snaprom_cli PROPERTIES OUTPUT_NAME snaprom)
target_link_libraries(snaprom_cli PRIVATE snaprom CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(snaprom_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(snaprom_cli PRIVATE SNAPROM_VERSION="${PROJECT_VERSION}")
snaprom_warnings(snaprom_cli)
install(TARGETS snaprom_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
