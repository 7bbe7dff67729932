/* Misuse suite for the C API: NULL everywhere, zero and inconsistent sizes,
 * out-of-range indices, bad struct sizes, and separate handles on separate threads.
 * Built with -fsanitize=address,undefined by scripts/test-capi; every call must
 * return a status (never crash) and leave outputs untouched on failure. */
#include "densify.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int passed, failed;

#define CHECK(cond)                                                              \
    do {                                                                         \
        if (cond) {                                                              \
            passed++;                                                            \
        } else {                                                                 \
            failed++;                                                            \
            fprintf(stderr, "%s:%d: CHECK(%s) failed; last error: %s\n", __FILE__, \
                    __LINE__, #cond, densify_last_error_message());              \
        }                                                                        \
    } while (0)

/* Checks a status and that the last error message mentions `needle`. */
#define CHECK_FAIL(call, want, needle)                                          \
    do {                                                                        \
        densify_status st_ = (call);                                            \
        CHECK(st_ == (want));                                                   \
        CHECK(strstr(densify_last_error_message(), (needle)) != NULL);          \
    } while (0)

/* A regular tetrahedron-like closed mesh: 4 vertices, 4 outward faces. */
static const float tet_pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static const uint32_t tet_idx[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

static densify_mesh_desc tet_desc(void) {
    densify_mesh_desc d = densify_mesh_desc_default();
    d.positions = tet_pos;
    d.vertex_count = 4;
    d.indices = tet_idx;
    d.index_count = 12;
    return d;
}

static densify_mesh *const SENTINEL = (densify_mesh *)(uintptr_t)0x1234;

static void test_create_misuse(void) {
    densify_mesh *m = SENTINEL;
    densify_mesh_desc d = tet_desc();

    CHECK_FAIL(densify_mesh_new(NULL, &m), DENSIFY_ERROR_NULL_POINTER, "`desc` is NULL");
    CHECK_FAIL(densify_mesh_new(&d, NULL), DENSIFY_ERROR_NULL_POINTER, "`out` is NULL");

    d = tet_desc();
    d.positions = NULL;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_NULL_POINTER, "positions");
    d = tet_desc();
    d.indices = NULL;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_NULL_POINTER, "indices");
    d = tet_desc();
    d.vertex_count = 0;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "vertex_count");
    d = tet_desc();
    d.index_count = 0;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "index_count");
    d = tet_desc();
    d.index_count = 11;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "multiple of 3");
    d = tet_desc();
    d.position_stride = 8;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "stride");
    d = tet_desc();
    d.vertex_count = (size_t)1 << 33;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "2^32");
    d = tet_desc();
    d.position_stride = SIZE_MAX / 2;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_ARGUMENT, "overflow");

    /* Index out of range, and the largest index. */
    uint32_t bad[12];
    memcpy(bad, tet_idx, sizeof bad);
    bad[7] = 4;
    d = tet_desc();
    d.indices = bad;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "indices[7] = 4 is out of range");
    bad[7] = 0xFFFFFFFFu;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "out of range");

    /* NaN and infinite coordinates. */
    float nanpos[12];
    memcpy(nanpos, tet_pos, sizeof nanpos);
    nanpos[4] = NAN;
    d = tet_desc();
    d.positions = nanpos;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "vertex 1");
    nanpos[4] = INFINITY;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "infinite");
    float nannorm[12] = {0};
    nannorm[11] = NAN;
    d = tet_desc();
    d.normals = nannorm;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "normal");

    /* Struct sizes: too small, too large. */
    d = tet_desc();
    d.size = 0;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_STRUCT_SIZE, "size");
    d.size = sizeof d + 8;
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_STRUCT_SIZE, "newer header");

    CHECK(m == SENTINEL); /* never written on failure */
}

static void test_old_struct_size_and_strides(void) {
    /* An older caller whose struct ends before `weld_by_position` gets the default. */
    densify_mesh_desc d = tet_desc();
    d.size = offsetof(densify_mesh_desc, weld_by_position);
    d.weld_by_position = false; /* past `size`: must be ignored */
    /* two coincident vertices (0 and 4): welded by default, so the mesh stays closed */
    float pos[15];
    memcpy(pos, tet_pos, sizeof tet_pos);
    pos[12] = pos[13] = pos[14] = 0.0f;
    uint32_t idx[12];
    memcpy(idx, tet_idx, sizeof idx);
    idx[3] = 4; /* face 1 uses the copy of vertex 0 */
    d.positions = pos;
    d.vertex_count = 5;
    d.indices = idx;
    densify_mesh *m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);
    densify_mesh_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    CHECK(densify_mesh_get_info(m, &info) == DENSIFY_OK);
    CHECK(info.vertex_count == 5);
    CHECK(info.boundary_edge_count == 0); /* welded: no seam holes */
    CHECK(info.edge_count == 6);
    CHECK(info.euler_characteristic == 2);
    CHECK(info.genus == 0);
    CHECK(info.is_manifold);
    densify_mesh_free(m);

    /* The same with welding switched off: vertex 4 splits the surface open. */
    d.size = sizeof d;
    d.weld_by_position = false;
    m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);
    CHECK(densify_mesh_get_info(m, &info) == DENSIFY_OK);
    CHECK(info.boundary_edge_count > 0);
    densify_mesh_free(m);

    /* Interleaved vertex buffer: position, normal, uv in 32 bytes. */
    float inter[4 * 8];
    for (int v = 0; v < 4; v++) {
        memcpy(&inter[v * 8], &tet_pos[v * 3], 3 * sizeof(float));
        inter[v * 8 + 3] = 0, inter[v * 8 + 4] = 0, inter[v * 8 + 5] = 1;
        inter[v * 8 + 6] = (float)v, inter[v * 8 + 7] = 0.5f;
    }
    d = tet_desc();
    d.positions = inter;
    d.position_stride = 32;
    d.normals = inter + 3;
    d.normal_stride = 32;
    d.uvs = inter + 6;
    d.uv_stride = 32;
    m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);
    const float *buf = NULL;
    size_t n = 0;
    CHECK(densify_mesh_buffer(m, DENSIFY_BUFFER_UVS, &buf, &n) == DENSIFY_OK);
    CHECK(n == 8 && buf[4] == 2.0f && buf[5] == 0.5f);
    CHECK(densify_mesh_buffer(m, DENSIFY_BUFFER_POSITIONS, &buf, &n) == DENSIFY_OK);
    CHECK(n == 12 && buf[3] == 1.0f && buf[11] == 1.0f);
    densify_mesh_free(m);
}

static void test_accessor_misuse(void) {
    densify_mesh_desc d = tet_desc();
    densify_mesh *m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);

    CHECK(densify_mesh_vertex_count(NULL) == 0);
    CHECK(densify_mesh_face_count(NULL) == 0);
    CHECK(densify_mesh_vertex_count(m) == 4);
    CHECK(densify_mesh_face_count(m) == 4);

    densify_mesh_info info;
    memset(&info, 0xAB, sizeof info);
    info.size = sizeof info;
    CHECK_FAIL(densify_mesh_get_info(NULL, &info), DENSIFY_ERROR_NULL_POINTER, "`mesh`");
    CHECK_FAIL(densify_mesh_get_info(m, NULL), DENSIFY_ERROR_NULL_POINTER, "`info`");
    info.size = 3;
    CHECK_FAIL(densify_mesh_get_info(m, &info), DENSIFY_ERROR_STRUCT_SIZE, "size");
    /* A prefix: only the fields inside `size` are written. */
    info.size = offsetof(densify_mesh_info, file_vertex_count);
    CHECK(densify_mesh_get_info(m, &info) == DENSIFY_OK);
    CHECK(info.vertex_count == 4);
    size_t untouched;
    memset(&untouched, 0xAB, sizeof untouched);
    CHECK(info.face_count == untouched);

    const float *buf = (const float *)tet_pos;
    size_t n = 77;
    CHECK_FAIL(densify_mesh_buffer(m, 99, &buf, &n), DENSIFY_ERROR_INVALID_ARGUMENT, "99");
    CHECK(buf == tet_pos && n == 77);
    CHECK_FAIL(densify_mesh_buffer(m, DENSIFY_BUFFER_POSITIONS, NULL, &n), DENSIFY_ERROR_NULL_POINTER, "data");
    CHECK_FAIL(densify_mesh_buffer(m, DENSIFY_BUFFER_POSITIONS, &buf, NULL), DENSIFY_ERROR_NULL_POINTER, "float_count");
    CHECK_FAIL(densify_mesh_buffer(NULL, DENSIFY_BUFFER_POSITIONS, &buf, &n), DENSIFY_ERROR_NULL_POINTER, "mesh");
    CHECK(densify_mesh_buffer(m, DENSIFY_BUFFER_NORMALS, &buf, &n) == DENSIFY_OK);
    CHECK(buf == NULL && n == 0);

    const uint32_t *idx = NULL;
    CHECK_FAIL(densify_mesh_indices(m, NULL, &n), DENSIFY_ERROR_NULL_POINTER, "indices");
    CHECK(densify_mesh_indices(m, &idx, &n) == DENSIFY_OK);
    CHECK(n == 12 && memcmp(idx, tet_idx, sizeof tet_idx) == 0);

    densify_mesh *c = SENTINEL;
    CHECK_FAIL(densify_mesh_clone(NULL, &c), DENSIFY_ERROR_NULL_POINTER, "mesh");
    CHECK_FAIL(densify_mesh_clone(m, NULL), DENSIFY_ERROR_NULL_POINTER, "out");
    CHECK(c == SENTINEL);
    CHECK(densify_mesh_clone(m, &c) == DENSIFY_OK);
    CHECK(densify_mesh_face_count(c) == 4);
    densify_mesh_free(c);

    /* Validation report: a clean mesh has no findings. */
    densify_report *r = NULL;
    CHECK_FAIL(densify_mesh_validate(NULL, &r), DENSIFY_ERROR_NULL_POINTER, "mesh");
    CHECK_FAIL(densify_mesh_validate(m, NULL), DENSIFY_ERROR_NULL_POINTER, "out");
    CHECK(densify_mesh_validate(m, &r) == DENSIFY_OK);
    CHECK(densify_report_count(r) == 0);
    densify_finding f;
    CHECK_FAIL(densify_report_get(r, 0, &f), DENSIFY_ERROR_INVALID_ARGUMENT, "past");
    CHECK(densify_report_message(r, 0) == NULL);
    CHECK(densify_report_message(NULL, 0) == NULL);
    CHECK(densify_report_count(NULL) == 0);
    densify_report_free(r);

    densify_mesh_free(m);
    densify_mesh_free(NULL);
    densify_report_free(NULL);
}

static void test_findings(void) {
    /* Tetrahedron plus a duplicate of face 0 and an unreferenced vertex 4. */
    float pos[15];
    memcpy(pos, tet_pos, sizeof tet_pos);
    pos[12] = 5, pos[13] = 5, pos[14] = 5;
    uint32_t idx[15];
    memcpy(idx, tet_idx, sizeof tet_idx);
    idx[12] = 0, idx[13] = 2, idx[14] = 1;
    densify_mesh_desc d = tet_desc();
    d.positions = pos;
    d.vertex_count = 5;
    d.indices = idx;
    d.index_count = 15;
    densify_mesh *m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);
    densify_report *r = NULL;
    CHECK(densify_mesh_validate(m, &r) == DENSIFY_OK);
    CHECK(densify_report_count(r) == 2);
    int dup = 0, unref = 0;
    for (size_t i = 0; i < densify_report_count(r); i++) {
        densify_finding f;
        CHECK(densify_report_get(r, i, &f) == DENSIFY_OK);
        CHECK(!f.fatal);
        CHECK(densify_report_message(r, i) != NULL);
        if (f.kind == DENSIFY_FINDING_DUPLICATE_FACE && f.element == 4 && f.other == 0) dup++;
        if (f.kind == DENSIFY_FINDING_UNREFERENCED_VERTEX && f.element == 4) unref++;
    }
    CHECK(dup == 1 && unref == 1);
    densify_report_free(r);
    densify_mesh_free(m);
}

static void test_status_names(void) {
    CHECK(strcmp(densify_status_name(DENSIFY_OK), "DENSIFY_OK") == 0);
    CHECK(strcmp(densify_status_name(DENSIFY_ERROR_INVALID_MESH), "DENSIFY_ERROR_INVALID_MESH") == 0);
    CHECK(strcmp(densify_status_name(-1), "DENSIFY_UNKNOWN_STATUS") == 0);
    CHECK(densify_last_error_message() != NULL);
}

/* Separate handles on separate threads; each thread also has its own last error. */
static void *worker(void *arg) {
    int id = (int)(intptr_t)arg;
    int ok = 1;
    if (densify_last_error_message()[0] != '\0') ok = 0; /* fresh thread: empty */
    for (int k = 0; k < 200; k++) {
        float pos[12];
        memcpy(pos, tet_pos, sizeof pos);
        pos[3] = 1.0f + (float)id;
        densify_mesh_desc d = tet_desc();
        d.positions = pos;
        densify_mesh *m = NULL;
        if (densify_mesh_new(&d, &m) != DENSIFY_OK) ok = 0;
        densify_mesh_info info;
        info.size = sizeof info;
        if (densify_mesh_get_info(m, &info) != DENSIFY_OK) ok = 0;
        if (info.bbox_max[0] != 1.0f + (float)id) ok = 0;
        densify_mesh_free(m);
        /* a failure on this thread sets only this thread's message */
        if (densify_mesh_new(NULL, &m) != DENSIFY_ERROR_NULL_POINTER) ok = 0;
    }
    if (!strstr(densify_last_error_message(), "desc")) ok = 0;
    return (void *)(intptr_t)ok;
}

static void test_threads(void) {
    pthread_t t[4];
    for (int i = 0; i < 4; i++) CHECK(pthread_create(&t[i], NULL, worker, (void *)(intptr_t)i) == 0);
    for (int i = 0; i < 4; i++) {
        void *ok = NULL;
        CHECK(pthread_join(t[i], &ok) == 0);
        CHECK(ok == (void *)1);
    }
}

int main(void) {
    test_status_names();
    test_create_misuse();
    test_old_struct_size_and_strides();
    test_accessor_misuse();
    test_findings();
    test_threads();
    printf("misuse: %d passed, %d failed\n", passed, failed);
    return failed != 0;
}
