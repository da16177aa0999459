// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_COMMAND_LABELS_OUT_H
#define SML_DEMO_COMMAND_LABELS_OUT_H

// The subcommands that carry a labeling to other formats (issue 18), as command.h's.

#include "command.h"

namespace sml::cli {

/// sml transfer: face labels to a classified LAS 1.4 point cloud (command_transfer.cpp).
Run add_transfer_command(CLI::App& app);
/// sml export: labeled.glb and tileset.json of a labeling (command_export.cpp).
Run add_export_command(CLI::App& app);

} // namespace sml::cli

#endif // SML_DEMO_COMMAND_LABELS_OUT_H
