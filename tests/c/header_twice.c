/* The header compiles warning-free as C99 and can be included twice. Also checks
 * that the version macros agree with the library's densify_version(). */
#include "densify.h"
#include "densify.h"

#include <stdio.h>
#include <string.h>

int main(void) {
    char expect[64];
    snprintf(expect, sizeof expect, "%d.%d.%d", DENSIFY_VERSION_MAJOR, DENSIFY_VERSION_MINOR,
             DENSIFY_VERSION_PATCH);
    if (strcmp(expect, densify_version()) != 0) {
        fprintf(stderr, "header says %s, library says %s\n", expect, densify_version());
        return 1;
    }
    if (strcmp(DENSIFY_VERSION_STRING, densify_version()) != 0) return 1;
    printf("header_twice (C): version %s\n", densify_version());
    return 0;
}
