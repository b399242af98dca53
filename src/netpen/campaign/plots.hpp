#pragma once
// The campaign's figures as gnuplot plot descriptions (io/plot.hpp); the caller renders them to
// DIR/plots/NAME.png. Built from the aggregate alone, so they match the tables.
#include <string>
#include <utility>
#include <vector>

#include "netpen/campaign/aggregate.hpp"
#include "netpen/io/plot.hpp"

namespace netpen::campaign {

struct CampaignFigure {
  std::string name;              // file stem under DIR/plots/
  std::vector<io::Plot> panels;  // stacked vertically when more than one
};

// errors (one ECDF panel per error figure, one line per set), min_net_distance (histogram per set),
// outcomes (bars per set), and recovery (recovery time per fault row) when any run had a fault.
std::vector<CampaignFigure> campaign_figures(const CampaignAggregate& a);

}  // namespace netpen::campaign
