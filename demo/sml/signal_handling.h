// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_CLI_SIGNAL_HANDLING_H
#define SML_CLI_SIGNAL_HANDLING_H

/// \file signal_handling.h
/// SIGINT and SIGTERM end the sml program cleanly: outputs in progress are
/// removed, a set switch in progress is finished first, and the exit code is
/// 130 (SIGINT) or 143 (SIGTERM), with one line on stderr.

namespace sml::cli {

/// Blocks SIGINT and SIGTERM in the calling thread (and so in every thread it
/// starts later) and starts one thread that waits for them with sigwait(). On a
/// signal that thread calls sml::abandon_outputs_in_progress() (which waits for
/// a commit of a Staged_output_folder to end, then removes this process's
/// staging folders and temporary files), prints
/// `sml: interrupted by SIGINT: ...` and ends the process with std::_Exit.
/// Call it first in main(), before any other thread exists.
void install_signal_handling();

} // namespace sml::cli

#endif // SML_CLI_SIGNAL_HANDLING_H
