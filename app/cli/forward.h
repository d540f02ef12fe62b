#pragma once
// The light `poise` front end hands what it does not link (the workbench, the ML and chart commands) to
// poise-full beside its own executable, with the process's original arguments.
namespace poise::cli {

/// remembers main()'s arguments for forwardToFull
void setForwardArguments(int argc, char** argv);
/// replaces this process by poise-full with the remembered arguments; returns only if that fails (after
/// printing why on stderr), with the exit code to use
int forwardToFull();

}  // namespace poise::cli
