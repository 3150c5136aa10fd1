# The report schema (docs/report.schema.json) compiled into a source file, so that the report
# readers need no file at run time; the build reconfigures when the schema changes. Sets
# OUT_VAR to the generated source (in the calling directory's binary dir).
function(coordkit_report_schema_source out_var)
  set(schema ${PROJECT_SOURCE_DIR}/docs/report.schema.json)
  file(READ ${schema} REPORT_SCHEMA)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/report_schema.cpp)
  configure_file(${PROJECT_SOURCE_DIR}/app/report_schema.cpp.in ${source} @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${schema})
  set(${out_var} ${source} PARENT_SCOPE)
endfunction()
