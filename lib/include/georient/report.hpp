// georient: the text and JSON reports of a solve job (what `georient solve` prints and writes
// with --json). Layer: report (target georient_report), above workflow: it renders a SolveReport
// (workflow.hpp) and computes nothing of its own. The HTML, SVG and GeoJSON outputs are in
// qa_report.hpp, in the same layer.
#pragma once

#include <iosfwd>
#include <string>

#include "georient/workflow.hpp"

namespace georient {

/// Human-readable report (what `georient solve` prints).
std::string format_text_report(const SolveReport& report);

/// JSON report; schema documented in docs/JSON_REPORT.md ("georient_report": 2).
std::string format_json_report(const SolveReport& report);

/// The same JSON report written to `out` record by record (byte-identical to
/// format_json_report), so that a report of millions of points needs no tree in memory.
void write_json_report(std::ostream& out, const SolveReport& report);

/// The same text report written to `out` (byte-identical to format_text_report).
void write_text_report(std::ostream& out, const SolveReport& report);

}  // namespace georient
