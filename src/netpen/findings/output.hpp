#pragma once
// The inspection's files (docs/inspection.md, "The report"): findings.json, coverage.json,
// findings.geojson (net-frame coordinates: x = arc length, y = depth; NOT WGS84) and one PNG crop
// per confirmed finding in crops/. JSON documents are built by pure functions; only
// write_inspection_outputs touches the disk, each file saved atomically.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/findings/finding_mapper.hpp"

namespace netpen::findings {

// The crop file of a finding, relative to the run folder ("crops/finding-007.png").
std::string crop_file_name(const Finding& f);

nlohmann::json findings_json(const FindingMapper& mapper, const std::vector<std::string>& crop_files);
nlohmann::json coverage_json(const CoverageMap& coverage);
nlohmann::json findings_geojson(const FindingMapper& mapper);
// The summary's `inspection` object: counts, the band's seen fraction, the gaps.
nlohmann::json inspection_summary_json(const FindingMapper& mapper);

// Writes DIR/findings.json, DIR/coverage.json, DIR/findings.geojson and DIR/crops/*.png (confirmed
// findings with a crop). Throws std::runtime_error naming the file on a write failure.
void write_inspection_outputs(const std::filesystem::path& dir, const FindingMapper& mapper);

}  // namespace netpen::findings
