/* Misuse suite for the C API: NULL everywhere, zero and inconsistent sizes,
 * out-of-range indices, bad struct sizes, and separate handles on separate threads.
 * Built with -fsanitize=address,undefined by scripts/test-capi; every call must
 * return a status (never crash) and leave outputs untouched on failure. */
#include "densify.h"

#include <math.h>
#include <stddef.h>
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
    d.index_count = 0; /* no faces: refused like a file without faces (below) */
    CHECK_FAIL(densify_mesh_new(&d, &m), DENSIFY_ERROR_INVALID_MESH, "the mesh has no faces");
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


/* An n x n vertex grid in the plane z = 0 (2 (n-1)^2 faces), with a bump in z when
 * `bump` is set. Caller frees both arrays. */
static densify_mesh *grid(int n, int bump) {
    float *pos = malloc(sizeof(float) * 3 * (size_t)(n * n));
    uint32_t *idx = malloc(sizeof(uint32_t) * 6 * (size_t)((n - 1) * (n - 1)));
    size_t k = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            float x = (float)i / (float)(n - 1), y = (float)j / (float)(n - 1);
            pos[3 * (i * n + j)] = x;
            pos[3 * (i * n + j) + 1] = y;
            pos[3 * (i * n + j) + 2] = bump ? 0.2f * sinf(6 * x) * cosf(5 * y) : 0.0f;
        }
    for (int i = 0; i + 1 < n; i++)
        for (int j = 0; j + 1 < n; j++) {
            uint32_t a = (uint32_t)(i * n + j), b = a + (uint32_t)n, c = b + 1, d = a + 1;
            idx[k++] = a, idx[k++] = b, idx[k++] = c;
            idx[k++] = a, idx[k++] = c, idx[k++] = d;
        }
    densify_mesh_desc desc = densify_mesh_desc_default();
    desc.positions = pos;
    desc.vertex_count = (size_t)(n * n);
    desc.indices = idx;
    desc.index_count = k;
    densify_mesh *m = NULL;
    densify_status st = densify_mesh_new(&desc, &m);
    free(pos);
    free(idx);
    return st == DENSIFY_OK ? m : NULL;
}

static void test_files(const char *tmpdir) {
    densify_mesh *m = SENTINEL;
    char path[1024];
    CHECK_FAIL(densify_mesh_load(NULL, &m), DENSIFY_ERROR_NULL_POINTER, "`path`");
    CHECK_FAIL(densify_mesh_load("x.obj", NULL), DENSIFY_ERROR_NULL_POINTER, "`out`");
    CHECK_FAIL(densify_mesh_load("", &m), DENSIFY_ERROR_INVALID_ARGUMENT, "empty");
    CHECK_FAIL(densify_mesh_load("/nonexistent/densify.obj", &m), DENSIFY_ERROR_IO, "/nonexistent/densify.obj");

    snprintf(path, sizeof path, "%s/bad.obj", tmpdir);
    FILE *f = fopen(path, "w");
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 zz\nf 1 2 3\n", f);
    fclose(f);
    CHECK_FAIL(densify_mesh_load(path, &m), DENSIFY_ERROR_PARSE, ":3");

    snprintf(path, sizeof path, "%s/nofaces.obj", tmpdir);
    f = fopen(path, "w");
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\n", f);
    fclose(f);
    CHECK_FAIL(densify_mesh_load(path, &m), DENSIFY_ERROR_INVALID_MESH, "nofaces.obj: the mesh has no faces");

    snprintf(path, sizeof path, "%s/range.obj", tmpdir);
    f = fopen(path, "w");
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", f);
    fclose(f);
    densify_status st = densify_mesh_load(path, &m);
    CHECK(st == DENSIFY_ERROR_PARSE || st == DENSIFY_ERROR_INVALID_MESH);
    CHECK(m == SENTINEL);

    /* Save and load back: the same mesh. */
    densify_mesh_desc d = tet_desc();
    densify_mesh *t = NULL;
    CHECK(densify_mesh_new(&d, &t) == DENSIFY_OK);
    CHECK_FAIL(densify_mesh_save(NULL, "x.obj"), DENSIFY_ERROR_NULL_POINTER, "`mesh`");
    CHECK_FAIL(densify_mesh_save(t, NULL), DENSIFY_ERROR_NULL_POINTER, "`path`");
    snprintf(path, sizeof path, "%s/tet.xyz", tmpdir);
    CHECK_FAIL(densify_mesh_save(t, path), DENSIFY_ERROR_INVALID_ARGUMENT, "extension");
    CHECK_FAIL(densify_mesh_save(t, "/nonexistent/dir/tet.obj"), DENSIFY_ERROR_IO, "/nonexistent");
    snprintf(path, sizeof path, "%s/tet.off", tmpdir);
    CHECK(densify_mesh_save(t, path) == DENSIFY_OK);
    densify_mesh *back = NULL;
    CHECK(densify_mesh_load(path, &back) == DENSIFY_OK);
    const float *p = NULL;
    const uint32_t *ix = NULL;
    size_t n = 0, ni = 0;
    CHECK(densify_mesh_buffer(back, DENSIFY_BUFFER_POSITIONS, &p, &n) == DENSIFY_OK);
    CHECK(densify_mesh_indices(back, &ix, &ni) == DENSIFY_OK);
    CHECK(n == 12 && memcmp(p, tet_pos, sizeof tet_pos) == 0);
    CHECK(ni == 12 && memcmp(ix, tet_idx, sizeof tet_idx) == 0);
    densify_mesh_free(back);
    densify_mesh_free(t);
}

static void test_detect_and_frozen(void) {
    densify_mesh *m = grid(12, 1);
    CHECK(m != NULL);
    densify_detection *det = (densify_detection *)SENTINEL;
    densify_detect_options o = densify_detect_options_default();
    CHECK(o.size == sizeof o && o.detector == DENSIFY_DETECTOR_NEURAL_GAS && o.nodes == 1500);
    CHECK_FAIL(densify_detect(NULL, &o, &det), DENSIFY_ERROR_NULL_POINTER, "`mesh`");
    CHECK_FAIL(densify_detect(m, &o, NULL), DENSIFY_ERROR_NULL_POINTER, "`out`");
    o.detector = 9;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_INVALID_ARGUMENT, "`detector` 9");
    o = densify_detect_options_default();
    o.nodes = 0;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_INVALID_ARGUMENT, "`nodes`");
    o = densify_detect_options_default();
    o.epochs = NAN;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_INVALID_ARGUMENT, "`epochs`");
    o = densify_detect_options_default();
    o.tessellation = 5;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_INVALID_ARGUMENT, "tessellation");
    o = densify_detect_options_default();
    o.detector = DENSIFY_DETECTOR_RANDOM;
    o.random_count = 0;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_INVALID_ARGUMENT, "random_count");
    o.size = 1;
    CHECK_FAIL(densify_detect(m, &o, &det), DENSIFY_ERROR_STRUCT_SIZE, "size");
    CHECK(det == (densify_detection *)SENTINEL);

    /* Random detector: exactly random_count distinct, ascending vertices. */
    o = densify_detect_options_default();
    o.detector = DENSIFY_DETECTOR_RANDOM;
    o.random_count = 5;
    CHECK(densify_detect(m, &o, &det) == DENSIFY_OK);
    const uint32_t *v = NULL;
    size_t n = 0;
    CHECK(densify_detection_vertices(det, &v, &n) == DENSIFY_OK);
    CHECK(n == 5 && densify_detection_count(det) == 5);
    for (size_t i = 1; i < n; i++) CHECK(v[i - 1] < v[i]);
    const float *pts = NULL;
    CHECK(densify_detection_points(det, &pts, &n) == DENSIFY_OK);
    CHECK(n == 5);
    CHECK_FAIL(densify_detection_points(NULL, &pts, &n), DENSIFY_ERROR_NULL_POINTER, "detection");
    CHECK(densify_detection_count(NULL) == 0);
    /* The random baseline has no field. */
    const float *field = NULL;
    CHECK(densify_detection_field(det, &field, &n) == DENSIFY_OK && n == 0);
    CHECK_FAIL(densify_detection_field(NULL, &field, &n), DENSIFY_ERROR_NULL_POINTER, "detection");
    CHECK_FAIL(densify_detection_field(det, NULL, &n), DENSIFY_ERROR_NULL_POINTER, "field");

    /* Mesh saliency: one field value in [0, 1] per vertex. */
    densify_detection *ms = NULL;
    o = densify_detect_options_default();
    o.detector = DENSIFY_DETECTOR_MESH_SALIENCY;
    CHECK(densify_detect(m, &o, &ms) == DENSIFY_OK);
    CHECK(densify_detection_field(ms, &field, &n) == DENSIFY_OK);
    size_t nv = 0;
    CHECK(densify_mesh_vertex_count(m) > 0);
    nv = densify_mesh_vertex_count(m);
    CHECK(n == nv);
    for (size_t i = 0; i < n; i++) CHECK(field[i] >= 0.0f && field[i] <= 1.0f);
    densify_detection_free(ms);

    /* Neural gas with few nodes runs (and is reproducible with the same seed). */
    densify_detection *ng1 = NULL, *ng2 = NULL;
    o = densify_detect_options_default();
    o.nodes = 20;
    o.seed = 3;
    CHECK(densify_detect(m, &o, &ng1) == DENSIFY_OK);
    CHECK(densify_detect(m, &o, &ng2) == DENSIFY_OK);
    const uint32_t *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    CHECK(densify_detection_vertices(ng1, &a, &na) == DENSIFY_OK);
    CHECK(densify_detection_vertices(ng2, &b, &nb) == DENSIFY_OK);
    CHECK(na == nb && memcmp(a, b, na * sizeof *a) == 0);
    densify_detection_free(ng1);
    densify_detection_free(ng2);

    /* Frozen sets. Vertex 0 of the grid is a corner in faces 0 and 1 (its 1-ring). */
    densify_frozen *fz = (densify_frozen *)SENTINEL;
    uint32_t seed0 = 0, bad = 144, badf = 242;
    CHECK_FAIL(densify_frozen_from_vertices(NULL, &seed0, 1, 1, &fz), DENSIFY_ERROR_NULL_POINTER, "mesh");
    CHECK_FAIL(densify_frozen_from_vertices(m, NULL, 1, 1, &fz), DENSIFY_ERROR_NULL_POINTER, "vertices");
    CHECK_FAIL(densify_frozen_from_vertices(m, &bad, 1, 1, &fz), DENSIFY_ERROR_INVALID_ARGUMENT, "vertex 144");
    CHECK_FAIL(densify_frozen_from_vertices(m, &seed0, 1, 1, NULL), DENSIFY_ERROR_NULL_POINTER, "out");
    CHECK_FAIL(densify_frozen_from_faces(m, &badf, 1, &fz), DENSIFY_ERROR_INVALID_ARGUMENT, "face 242");
    CHECK_FAIL(densify_frozen_from_detection(m, NULL, 1, &fz), DENSIFY_ERROR_NULL_POINTER, "detection");
    CHECK(fz == (densify_frozen *)SENTINEL);
    CHECK(densify_frozen_from_vertices(m, &seed0, 1, 1, &fz) == DENSIFY_OK);
    const uint32_t *ff = NULL;
    CHECK(densify_frozen_faces(fz, &ff, &n) == DENSIFY_OK);
    CHECK(n == 2 && ff[0] == 0 && ff[1] == 1);
    densify_frozen_free(fz);
    /* rings 0 freezes nothing; an empty seed list too. */
    CHECK(densify_frozen_from_vertices(m, &seed0, 1, 0, &fz) == DENSIFY_OK);
    CHECK(densify_frozen_count(fz) == 0);
    densify_frozen_free(fz);
    CHECK(densify_frozen_from_vertices(m, NULL, 0, 3, &fz) == DENSIFY_OK);
    CHECK(densify_frozen_count(fz) == 0);
    densify_frozen_free(fz);
    /* Around the random detection: every face containing a detected vertex. */
    CHECK(densify_frozen_from_detection(m, det, 1, &fz) == DENSIFY_OK);
    CHECK(densify_frozen_count(fz) >= 5);
    densify_frozen_free(fz);
    CHECK(densify_frozen_count(NULL) == 0);
    densify_frozen_free(NULL);
    densify_detection_free(det);
    densify_detection_free(NULL);
    densify_mesh_free(m);
}

static bool cancel_at_half(void *user, double fraction) {
    int *calls = (int *)user;
    (*calls)++;
    return fraction < 0.5;
}

/* The error-bounded mode: validation, a real bounded run, and callers built against
 * the header before these fields. */
static void test_simplify_error_bound(void) {
    densify_mesh *m = grid(41, 1); /* 3200 faces, curved */
    densify_simplified *s = (densify_simplified *)SENTINEL;
    densify_simplify_options o = densify_simplify_options_default();
    CHECK(o.max_metro_error == 0 && o.metro_error_stat == 0 && o.metro_samples == 0);
    o.max_metro_error = NAN;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "max_metro_error");
    o.max_metro_error = 0.002;
    o.metro_error_stat = 7;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "metro_error_stat");
    CHECK(s == (densify_simplified *)SENTINEL);
    o.metro_error_stat = 0;
    o.metro_samples = 20000;
    o.target_faces = 1; /* no floor */
    CHECK(densify_simplify(m, NULL, &o, &s) == DENSIFY_OK);
    densify_simplify_stats st;
    memset(&st, 0, sizeof st);
    st.size = sizeof st;
    CHECK(densify_simplified_stats(s, &st) == DENSIFY_OK);
    CHECK(st.metro_error > 0 && st.metro_error <= 0.002);
    CHECK(st.faces_out < 800 && st.faces_out == densify_mesh_face_count(densify_simplified_mesh(s)));
    /* A looser bound gives fewer faces. */
    densify_simplified *s2 = NULL;
    o.max_metro_error = 0.008;
    CHECK(densify_simplify(m, NULL, &o, &s2) == DENSIFY_OK);
    densify_simplify_stats st2;
    memset(&st2, 0, sizeof st2);
    st2.size = sizeof st2;
    CHECK(densify_simplified_stats(s2, &st2) == DENSIFY_OK);
    CHECK(st2.faces_out < st.faces_out && st2.metro_error <= 0.008);
    /* Stats read through an older, shorter struct leave the new field alone. */
    st2.metro_error = 123;
    st2.size = offsetof(densify_simplify_stats, metro_error);
    CHECK(densify_simplified_stats(s2, &st2) == DENSIFY_OK);
    CHECK(st2.metro_error == 123);
    densify_simplified_free(s2);
    densify_simplified_free(s);
    /* Options from before the bound (shorter size): a plain 10 % run, error -1. */
    o = densify_simplify_options_default();
    o.max_metro_error = 0.5; /* not read */
    o.size = offsetof(densify_simplify_options, max_metro_error);
    CHECK(densify_simplify(m, NULL, &o, &s) == DENSIFY_OK);
    memset(&st, 0, sizeof st);
    st.size = sizeof st;
    CHECK(densify_simplified_stats(s, &st) == DENSIFY_OK);
    CHECK(st.metro_error == -1 && st.faces_out <= 320 && st.faces_out >= 318);
    densify_simplified_free(s);
    densify_mesh_free(m);
}

static void test_simplify_and_metro(void) {
    densify_mesh *m = grid(21, 0); /* 800 faces, flat */
    densify_mesh *other = grid(5, 0);
    densify_simplified *s = (densify_simplified *)SENTINEL;
    densify_simplify_options o = densify_simplify_options_default();
    CHECK(o.size == sizeof o && o.target_faces == 0 && o.target_ratio == 0.1 && o.progress == NULL);
    CHECK_FAIL(densify_simplify(NULL, NULL, &o, &s), DENSIFY_ERROR_NULL_POINTER, "`mesh`");
    CHECK_FAIL(densify_simplify(m, NULL, &o, NULL), DENSIFY_ERROR_NULL_POINTER, "`out`");
    o.target_ratio = 0.0;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "target_ratio");
    o.target_ratio = 1.5;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "target_ratio");
    o = densify_simplify_options_default();
    o.max_error = -1;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "max_error");
    o = densify_simplify_options_default();
    o.min_normal_cos = 2;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "min_normal_cos");
    o = densify_simplify_options_default();
    CHECK(o.boundary_weight == 100 && o.seam_weight == 1000);
    o.seam_weight = -1;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "seam_weight");
    o = densify_simplify_options_default();
    CHECK(o.normal_weight == 0.001 && o.uv_weight == 0.01);
    o.uv_weight = NAN;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "uv_weight");
    o = densify_simplify_options_default();
    CHECK(o.block_faces == 16384 && o.block_share == 1.5);
    o.block_share = 0.5;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "block_share");
    o.block_share = INFINITY;
    CHECK_FAIL(densify_simplify(m, NULL, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "block_share");
    o = densify_simplify_options_default();
    /* a caller built against the header without `seam_weight` (smaller size) */
    o.size = offsetof(densify_simplify_options, seam_weight);
    o.seam_weight = -1; /* not read */
    CHECK(densify_simplify(m, NULL, &o, &s) == DENSIFY_OK);
    densify_simplified_free(s);
    s = (densify_simplified *)SENTINEL;
    o = densify_simplify_options_default();
    /* a frozen set made for another mesh */
    densify_frozen *wrong = NULL;
    uint32_t v0 = 0;
    CHECK(densify_frozen_from_vertices(other, &v0, 1, 1, &wrong) == DENSIFY_OK);
    CHECK_FAIL(densify_simplify(m, wrong, &o, &s), DENSIFY_ERROR_INVALID_ARGUMENT, "made for a mesh with 32 faces");
    densify_frozen_free(wrong);
    /* Cancelling (the simplifier reports progress every few thousand collapses, so
     * this needs a larger mesh: 19602 faces). */
    densify_mesh *big = grid(100, 1);
    int calls = 0;
    o.target_faces = 100;
    o.progress = cancel_at_half;
    o.progress_user_data = &calls;
    CHECK_FAIL(densify_simplify(big, NULL, &o, &s), DENSIFY_ERROR_CANCELLED, "cancel");
    CHECK(calls >= 2);
    CHECK(s == (densify_simplified *)SENTINEL);
    /* Parallel blocks: 19602 faces in blocks of about 2048 are 8 blocks; the default
     * (16384) and 0 run in one piece. Every run meets the budget. */
    size_t block_faces[3] = {2048, 16384, 0}, blocks[3] = {8, 1, 1};
    for (int i = 0; i < 3; i++) {
        o = densify_simplify_options_default();
        o.target_faces = 2000;
        o.block_faces = block_faces[i];
        CHECK(densify_simplify(big, NULL, &o, &s) == DENSIFY_OK);
        densify_simplify_stats bs;
        memset(&bs, 0, sizeof bs);
        bs.size = sizeof bs;
        CHECK(densify_simplified_stats(s, &bs) == DENSIFY_OK);
        CHECK(bs.blocks == blocks[i] && bs.target_reached && bs.faces_out >= 1998);
        densify_simplified_free(s);
        s = (densify_simplified *)SENTINEL;
    }
    o = densify_simplify_options_default();
    densify_mesh_free(big);

    /* A real run: 100 faces, a frozen patch around the centre vertex 220. */
    densify_frozen *fz = NULL;
    uint32_t centre = 220;
    CHECK(densify_frozen_from_vertices(m, &centre, 1, 2, &fz) == DENSIFY_OK);
    size_t nfz = densify_frozen_count(fz);
    CHECK(nfz == 24); /* 2-ring faces of an interior grid vertex: 6 + 18 */
    o = densify_simplify_options_default();
    o.target_faces = 100;
    CHECK(densify_simplify(m, fz, &o, &s) == DENSIFY_OK);
    densify_simplify_stats st;
    memset(&st, 0, sizeof st);
    st.size = sizeof st;
    CHECK(densify_simplified_stats(s, &st) == DENSIFY_OK);
    CHECK(st.faces_in == 800 && st.target_faces == 100);
    CHECK(st.faces_out <= 100 && st.faces_out >= 98 && st.target_reached);
    CHECK(st.frozen_faces == nfz);
    CHECK(densify_simplified_reason(s) == NULL);
    const densify_mesh *out = densify_simplified_mesh(s);
    CHECK(densify_mesh_face_count(out) == st.faces_out);
    /* Frozen output faces are their input faces, bit for bit. */
    const uint32_t *frozen_out = NULL, *face_origin = NULL, *vertex_origin = NULL;
    size_t nf = 0, no = 0, nv = 0;
    CHECK(densify_simplified_origin(s, DENSIFY_ORIGIN_FROZEN_FACES, &frozen_out, &nf) == DENSIFY_OK);
    CHECK(densify_simplified_origin(s, DENSIFY_ORIGIN_FACES, &face_origin, &no) == DENSIFY_OK);
    CHECK(densify_simplified_origin(s, DENSIFY_ORIGIN_VERTICES, &vertex_origin, &nv) == DENSIFY_OK);
    CHECK(nf == nfz && no == st.faces_out && nv == densify_mesh_vertex_count(out));
    const float *pin = NULL, *pout = NULL;
    const uint32_t *iin = NULL, *iout = NULL;
    size_t dummy = 0;
    densify_mesh_buffer(m, DENSIFY_BUFFER_POSITIONS, &pin, &dummy);
    densify_mesh_buffer(out, DENSIFY_BUFFER_POSITIONS, &pout, &dummy);
    densify_mesh_indices(m, &iin, &dummy);
    densify_mesh_indices(out, &iout, &dummy);
    int same = 1;
    for (size_t i = 0; i < nf; i++) {
        uint32_t fo = frozen_out[i], fi = face_origin[fo];
        for (int c = 0; c < 3; c++)
            if (memcmp(&pout[3 * iout[3 * fo + c]], &pin[3 * iin[3 * fi + c]], 3 * sizeof(float)) != 0) same = 0;
    }
    CHECK(same);
    const uint32_t *tbl = (const uint32_t *)tet_idx;
    CHECK_FAIL(densify_simplified_origin(s, 9, &tbl, &nf), DENSIFY_ERROR_INVALID_ARGUMENT, "`which` 9");
    CHECK(tbl == tet_idx);
    CHECK_FAIL(densify_simplified_stats(NULL, &st), DENSIFY_ERROR_NULL_POINTER, "result");
    CHECK_FAIL(densify_simplified_stats(s, NULL), DENSIFY_ERROR_NULL_POINTER, "stats");
    CHECK(densify_simplified_mesh(NULL) == NULL);
    CHECK(densify_simplified_reason(NULL) == NULL);

    /* Metro: a flat grid simplified stays in its plane, so the error is ~0. */
    densify_metro_result r;
    memset(&r, 0, sizeof r);
    r.size = sizeof r;
    CHECK_FAIL(densify_metro(NULL, out, NULL, &r), DENSIFY_ERROR_NULL_POINTER, "reference");
    CHECK_FAIL(densify_metro(m, NULL, NULL, &r), DENSIFY_ERROR_NULL_POINTER, "approximation");
    CHECK_FAIL(densify_metro(m, out, NULL, NULL), DENSIFY_ERROR_NULL_POINTER, "result");
    densify_metro_options mo = densify_metro_options_default();
    mo.region_center_count = 1;
    CHECK_FAIL(densify_metro(m, out, &mo, &r), DENSIFY_ERROR_NULL_POINTER, "region_centers");
    float c[3] = {0.5f, 0.5f, 0.0f};
    mo.region_centers = c;
    mo.region_radius = -1;
    CHECK_FAIL(densify_metro(m, out, &mo, &r), DENSIFY_ERROR_INVALID_ARGUMENT, "region_radius");
    mo.vertex_samples = mo.edge_samples = mo.face_samples = false;
    mo.region_radius = 0.05;
    CHECK(densify_metro(m, out, &mo, &r) != DENSIFY_OK); /* no samples at all */
    mo = densify_metro_options_default();
    mo.region_centers = c;
    mo.region_center_count = 1;
    mo.region_radius = 0.05;
    CHECK(densify_metro(m, out, &mo, &r) == DENSIFY_OK);
    CHECK(r.hausdorff < 1e-6 && r.forward_samples > 0 && r.backward_samples > 0);
    CHECK(r.bbox_diagonal > 1.4142 && r.bbox_diagonal < 1.4143);
    CHECK(r.region_samples > 0 && r.region_hausdorff < 1e-6);
    r.size = 0;
    CHECK_FAIL(densify_metro(m, out, NULL, &r), DENSIFY_ERROR_STRUCT_SIZE, "size");

    densify_simplified_free(s);
    densify_simplified_free(NULL);
    densify_frozen_free(fz);
    densify_mesh_free(other);
    densify_mesh_free(m);
}

static bool cancel_always(void *user, double fraction) {
    (void)user;
    (void)fraction;
    return false;
}

static void test_lod(const char *tmpdir) {
    densify_mesh *m = grid(60, 1); /* 6962 faces */
    densify_lod_set *set = (densify_lod_set *)SENTINEL;
    densify_lod_options o = densify_lod_options_default();
    CHECK(o.size == sizeof o && o.level_count == 4 && o.face_counts == NULL && o.rings == 0);
    CHECK_FAIL(densify_lod_build(NULL, &o, &set), DENSIFY_ERROR_NULL_POINTER, "`mesh`");
    CHECK_FAIL(densify_lod_build(m, &o, NULL), DENSIFY_ERROR_NULL_POINTER, "`out`");
    o.face_counts_len = 2;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_NULL_POINTER, "face_counts");
    size_t rising[2] = {2000, 3000};
    o.face_counts = rising;
    o.nodes = 30;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "decreasing");
    o = densify_lod_options_default();
    o.level_count = 0;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "level_count");
    o = densify_lod_options_default();
    CHECK(o.detector == DENSIFY_DETECTOR_LEARNED && o.preserve == DENSIFY_PRESERVE_WEIGHT);
    CHECK(o.weight_strength == 8.0 && o.weight_radius == 0.05 && o.weight_source == DENSIFY_WEIGHT_SOURCE_FIELD);
    CHECK(o.weight_sharpen == 3.0);
    o.detector = 9;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "`detector` 9");
    o = densify_lod_options_default();
    o.preserve = 3;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "`preserve` 3");
    o = densify_lod_options_default();
    o.weight_source = 2;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "`weight_source` 2");
    o = densify_lod_options_default();
    o.weight_strength = -1.0;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "strength");
    o = densify_lod_options_default();
    o.weight_radius = NAN;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "radius");
    o = densify_lod_options_default();
    o.weight_sharpen = 0.0;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_INVALID_ARGUMENT, "sharpening");
    o = densify_lod_options_default();
    o.nodes = 30;
    o.progress = cancel_always;
    CHECK_FAIL(densify_lod_build(m, &o, &set), DENSIFY_ERROR_CANCELLED, "cancel");
    CHECK(set == (densify_lod_set *)SENTINEL);

    /* Explicit counts, the paper's method: neural gas, frozen 1-rings. */
    size_t counts[3] = {3000, 2000, 1200};
    o = densify_lod_options_default();
    o.detector = DENSIFY_DETECTOR_NEURAL_GAS;
    o.preserve = DENSIFY_PRESERVE_FREEZE;
    o.nodes = 30;
    o.seed = 2;
    o.face_counts = counts;
    o.face_counts_len = 3;
    o.rings = 1;
    CHECK(densify_lod_build(m, &o, &set) == DENSIFY_OK);
    CHECK(densify_lod_set_level_count(set) == 3);
    for (size_t i = 0; i < 3; i++) {
        densify_lod_level lv;
        lv.size = sizeof lv;
        CHECK(densify_lod_set_level(set, i, &lv) == DENSIFY_OK);
        CHECK(lv.target_faces == counts[i] && lv.faces <= counts[i] && lv.faces + 2 >= counts[i]);
        CHECK(lv.ring == 1 && lv.frozen_faces > 0);
        CHECK(lv.hausdorff >= 0 && lv.bbox_diagonal > 0);
        CHECK(densify_mesh_face_count(densify_lod_set_level_mesh(set, i)) == lv.faces);
    }
    densify_lod_level lv;
    lv.size = sizeof lv;
    CHECK_FAIL(densify_lod_set_level(set, 3, &lv), DENSIFY_ERROR_INVALID_ARGUMENT, "level 3");
    CHECK_FAIL(densify_lod_set_level(NULL, 0, &lv), DENSIFY_ERROR_NULL_POINTER, "set");
    CHECK(densify_lod_set_level_mesh(set, 3) == NULL);
    CHECK(densify_lod_set_level_mesh(NULL, 0) == NULL);
    CHECK(densify_lod_set_level_count(NULL) == 0);
    CHECK(densify_detection_count(densify_lod_set_detection(set)) > 0);
    CHECK(densify_lod_set_detection(NULL) == NULL);
    char path[1024];
    snprintf(path, sizeof path, "%s/lods.obj", tmpdir);
    CHECK_FAIL(densify_lod_set_save_gltf(set, path), DENSIFY_ERROR_INVALID_ARGUMENT, ".glb");
    CHECK_FAIL(densify_lod_set_save_gltf(set, NULL), DENSIFY_ERROR_NULL_POINTER, "path");
    snprintf(path, sizeof path, "%s/lods.glb", tmpdir);
    CHECK(densify_lod_set_save_gltf(set, path) == DENSIFY_OK);
    densify_mesh *back = NULL;
    CHECK(densify_mesh_load(path, &back) == DENSIFY_OK);
    densify_mesh_free(back);
    densify_lod_set_free(set);
    densify_lod_set_free(NULL);

    /* The default mode: the learned detector, weighted quadrics, nothing frozen. */
    o = densify_lod_options_default();
    o.face_counts = counts;
    o.face_counts_len = 3;
    CHECK(densify_lod_build(m, &o, &set) == DENSIFY_OK);
    for (size_t i = 0; i < 3; i++) {
        densify_lod_level lv;
        lv.size = sizeof lv;
        CHECK(densify_lod_set_level(set, i, &lv) == DENSIFY_OK);
        CHECK(lv.faces <= counts[i] && lv.faces + 2 >= counts[i] && lv.frozen_faces == 0);
    }
    densify_lod_set_free(set);
    densify_mesh_free(m);
}

static void test_render(void) {
    densify_mesh_desc d = tet_desc();
    densify_mesh *m = NULL;
    CHECK(densify_mesh_new(&d, &m) == DENSIFY_OK);
    densify_render_options o = densify_render_options_default();
    CHECK(o.size == sizeof o && o.width == 256 && o.height == 256 && o.samples == 3);
    o.width = 64;
    o.height = 48;
    size_t need = 0;
    CHECK(densify_render_buffer_size(&o, &need) == DENSIFY_OK);
    CHECK(need == 64 * 48 * 4);
    CHECK(densify_render_buffer_size(NULL, &need) == DENSIFY_OK && need == 256 * 256 * 4);
    CHECK_FAIL(densify_render_buffer_size(&o, NULL), DENSIFY_ERROR_NULL_POINTER, "bytes");

    size_t n = 64 * 48 * 4;
    uint8_t *px = malloc(n), *again = malloc(n);
    CHECK(px != NULL && again != NULL);
    memset(px, 0xab, n);
    CHECK_FAIL(densify_render_rgba(NULL, &o, px, n), DENSIFY_ERROR_NULL_POINTER, "mesh");
    CHECK_FAIL(densify_render_rgba(m, &o, NULL, n), DENSIFY_ERROR_NULL_POINTER, "pixels");
    CHECK_FAIL(densify_render_rgba(m, &o, px, n - 1), DENSIFY_ERROR_INVALID_ARGUMENT, "pixels_size");
    densify_render_options bad = o;
    bad.view = 9;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "view");
    bad = o;
    bad.view = DENSIFY_VIEW_ORBIT;
    bad.elevation = 100;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "elevation");
    bad = o;
    bad.view = DENSIFY_VIEW_ORBIT;
    bad.azimuth = NAN;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "azimuth");
    bad = o;
    bad.up = 7;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "`up`");
    bad = o;
    bad.shading = 2;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "shading");
    bad = o;
    bad.samples = 0;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "samples");
    bad = o;
    bad.width = 0;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_INVALID_ARGUMENT, "0x48");
    bad = o;
    bad.width = 20000;
    CHECK_FAIL(densify_render_buffer_size(&bad, &need), DENSIFY_ERROR_INVALID_ARGUMENT, "out of range");
    bad = o;
    bad.width = 16384;
    bad.height = 16384;
    CHECK_FAIL(densify_render_buffer_size(&bad, &need), DENSIFY_ERROR_INVALID_ARGUMENT, "million samples");
    bad = o;
    bad.size = 3;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_STRUCT_SIZE, "size");
    bad.size = sizeof bad + 8;
    CHECK_FAIL(densify_render_rgba(m, &bad, px, n), DENSIFY_ERROR_STRUCT_SIZE, "newer header");
    /* Nothing was written by the failures. */
    size_t untouched = 0;
    for (size_t i = 0; i < n; i++) untouched += px[i] == 0xab;
    CHECK(untouched == n);

    CHECK(densify_render_rgba(m, &o, px, n) == DENSIFY_OK);
    CHECK(px[3] == 255 && px[0] != 0xab);                   /* opaque background */
    size_t centre = (24 * 64 + 32) * 4;
    CHECK(px[centre + 3] == 255 && memcmp(px + centre, px, 3) != 0); /* the mesh */
    CHECK(densify_render_rgba(m, &o, again, n) == DENSIFY_OK);
    CHECK(memcmp(px, again, n) == 0);                        /* deterministic */
    o.transparent = 1;
    o.wireframe = 1;
    o.view = DENSIFY_VIEW_ISO;
    o.up = DENSIFY_UP_Z;
    o.shading = DENSIFY_SHADING_FLAT;
    CHECK(densify_render_rgba(m, &o, px, n) == DENSIFY_OK);
    CHECK(px[3] == 0 && px[centre + 3] == 255);              /* transparent corner */
    /* A caller built before `samples` existed gets the default (3). */
    o = densify_render_options_default();
    o.width = 64;
    o.height = 48;
    o.size = offsetof(densify_render_options, samples);
    o.samples = 99; /* not read */
    CHECK(densify_render_rgba(m, &o, again, n) == DENSIFY_OK);
    o = densify_render_options_default();
    o.width = 64;
    o.height = 48;
    CHECK(densify_render_rgba(m, &o, px, n) == DENSIFY_OK);
    CHECK(memcmp(px, again, n) == 0);
    free(px);
    free(again);
    densify_mesh_free(m);
}

int main(int argc, char **argv) {
    const char *tmpdir = argc > 1 ? argv[1] : "/tmp";
    test_status_names();
    test_create_misuse();
    test_old_struct_size_and_strides();
    test_accessor_misuse();
    test_findings();
    test_files(tmpdir);
    test_detect_and_frozen();
    test_simplify_and_metro();
    test_simplify_error_bound();
    test_lod(tmpdir);
    test_render();
    test_threads();
    printf("misuse: %d passed, %d failed\n", passed, failed);
    return failed != 0;
}
