/* A program that keeps running while the library is reinstalled under it.
 *
 *   reinstall MESH   loads MESH, prints "loaded", waits for a line on stdin, then
 *                    detects, freezes, simplifies and measures (code it has not run
 *                    yet), and prints "ok FACES".
 *
 * scripts/test-capi starts it against the installed library, reinstalls the library
 * while it waits, and checks that it still finishes: the install step replaces the
 * library file instead of overwriting the one the program has mapped. */
#include <densify.h>

#include <stdio.h>

static int fail(const char *what) {
    fprintf(stderr, "reinstall: %s: %s\n", what, densify_last_error_message());
    return 1;
}

int main(int argc, char **argv) {
    densify_mesh *mesh = NULL;
    densify_detection *det = NULL;
    densify_frozen *frozen = NULL;
    densify_simplified *out = NULL;
    char line[64];
    if (argc != 2) {
        fprintf(stderr, "usage: reinstall MESH\n");
        return 2;
    }
    if (densify_mesh_load(argv[1], &mesh) != DENSIFY_OK) return fail("load");
    printf("loaded %s\n", densify_version());
    fflush(stdout);
    if (!fgets(line, sizeof line, stdin)) return 2;

    densify_detect_options d = densify_detect_options_default();
    d.nodes = 100;
    if (densify_detect(mesh, &d, &det) != DENSIFY_OK) return fail("detect");
    if (densify_frozen_from_detection(mesh, det, 1, &frozen) != DENSIFY_OK) return fail("frozen");
    densify_simplify_options o = densify_simplify_options_default();
    o.target_faces = 1000;
    if (densify_simplify(mesh, frozen, &o, &out) != DENSIFY_OK) return fail("simplify");
    densify_metro_options mo = densify_metro_options_default();
    densify_metro_result r;
    r.size = sizeof r;
    if (densify_metro(mesh, densify_simplified_mesh(out), &mo, &r) != DENSIFY_OK) return fail("metro");
    printf("ok %zu\n", densify_mesh_face_count(densify_simplified_mesh(out)));
    densify_simplified_free(out);
    densify_frozen_free(frozen);
    densify_detection_free(det);
    densify_mesh_free(mesh);
    return 0;
}
