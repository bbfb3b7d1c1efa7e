/* main.c: the cfii executable; everything else is in the library. */
#include "cfii/cli.h"

int main(int argc, char **argv)
{
    return cli_main(argc, argv);
}
