// netpen render: not implemented yet; registers nothing until its module lands.
#include "commands.hpp"

namespace netpen::app {

void register_render(CLI::App& /*app*/) {}

}  // namespace netpen::app
