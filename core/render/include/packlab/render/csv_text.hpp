// Reading our own CSV files (the series CSVs, the VEM history, a study's tables): no quoting, as
// they never quote. Shared by the results reader, the VEM history and the study report.
#pragma once
#include <string>
#include <vector>

namespace packlab::render {

// The header's fields and every non-empty row's, with its line number. UserError
// "PATH: <cannot_read>" when the file cannot be opened, "PATH: <no_header>" when it has no header
// line, and "PATH:LINE: N fields, the header has M" for a row of another width.
struct CsvText {
    struct Row {
        int line;
        std::vector<std::string> fields;
    };
    std::vector<std::string> header;
    std::vector<Row> rows;
};
CsvText read_csv_text(const std::string& path, const std::string& cannot_read, const std::string& no_header);

}  // namespace packlab::render
