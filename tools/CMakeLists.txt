# tools/: command-line front ends. They turn flags into library calls and exit codes.
