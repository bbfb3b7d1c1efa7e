/*
 * cli.h: the command line of cfii (run, check, --help, --version).
 */
#ifndef CFII_CLI_H
#define CFII_CLI_H

/* Runs the command line; returns the process exit status (cfii_status values). */
int cli_main(int argc, char **argv);

#endif
