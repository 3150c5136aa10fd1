#pragma once
// The schema of report.json (docs/report.schema.json, compiled into the program): every report
// reader (verify, plot, regress) checks a report against it before reading a field.
#include "json_schema.hpp"

namespace coordkit::app {

const JsonSchema& report_schema();

}  // namespace coordkit::app
