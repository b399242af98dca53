// netpen survey: not implemented yet; registers nothing until its module lands.
#include "commands.hpp"

namespace netpen::app {

void register_survey(CLI::App& /*app*/) {}

}  // namespace netpen::app
