/* The C side of vp4d's image clustering: every cluster entry point, its
 * negative cases, struct layouts, 4 threads on one model. Built by
 * tests/c_cluster.rs with cc -std=c99 -Wall -Wextra -Wpedantic -Werror,
 * linked statically and dynamically. Usage: cluster MODEL (a COLMAP model
 * directory or a .csv of poses with tie points enough for every method).
 * It prints, for each method with groups of 4 and with 3 clusters:
 *   group METHOD TARGET INDEX IDS...
 *   medoids METHOD TARGET IDS...
 *   quality METHOD TARGET ... (counts, and doubles as their 64 bits in hex)
 * after a "model SOURCE IMAGES CAMERAS POINTS" line, for the Rust side to
 * compare with its own clustering of the same model, and ends with
 * "all C cluster checks passed". */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vp4d.h"

/* The _desc_init functions fill a struct like any output: up to the
 * struct_size the caller sets first. */
#define INIT(fn, d) ((d)->struct_size = (uint32_t)sizeof *(d), fn(d))

/* C99 has no _Static_assert: a negative array size fails the build. */
#define STATIC_ASSERT(cond, name) typedef char static_assert_##name[(cond) ? 1 : -1]
STATIC_ASSERT(sizeof(vp4d_image_model_info) == 24, model_info_size);
STATIC_ASSERT(offsetof(vp4d_image_model_info, images) == 8, model_info_images);
STATIC_ASSERT(offsetof(vp4d_image_model_info, points) == 16, model_info_points);
STATIC_ASSERT(sizeof(vp4d_cluster_desc) == 64, cluster_desc_size);
STATIC_ASSERT(offsetof(vp4d_cluster_desc, clusters) == 12, cluster_desc_clusters);
STATIC_ASSERT(offsetof(vp4d_cluster_desc, seed) == 16, cluster_desc_seed);
STATIC_ASSERT(offsetof(vp4d_cluster_desc, has_ground) == 24, cluster_desc_has_ground);
STATIC_ASSERT(offsetof(vp4d_cluster_desc, ground) == 32, cluster_desc_ground);
STATIC_ASSERT(sizeof(vp4d_grouping_info) == 96, grouping_info_size);
STATIC_ASSERT(offsetof(vp4d_grouping_info, images_in_no_group) == 28, grouping_info_no_group);
STATIC_ASSERT(offsetof(vp4d_grouping_info, mean_shared_points) == 40, grouping_info_shared);
STATIC_ASSERT(offsetof(vp4d_grouping_info, mean_footprint_overlap) == 56, grouping_info_overlap);
STATIC_ASSERT(offsetof(vp4d_grouping_info, ground) == 64, grouping_info_ground);
/* The method names below are indexed by these constants. */
STATIC_ASSERT(VP4D_CLUSTER_SEQUENCE == 0 && VP4D_CLUSTER_GRID == 1, method_numbers_a);
STATIC_ASSERT(VP4D_CLUSTER_RAY_GROUND == 2 && VP4D_CLUSTER_SHARED_POINTS == 3, method_numbers_b);

static const char *const METHOD_NAMES[4] = {"sequence", "grid", "ray-ground", "shared-points"};

static int failures = 0;

#define CHECK(cond)                                                                           \
    do {                                                                                      \
        if (!(cond)) {                                                                        \
            fprintf(stderr, "%s:%d: check failed: %s (last error: %s)\n", __FILE__, __LINE__, \
                    #cond, vp4d_last_error_message());                                        \
            failures++;                                                                       \
        }                                                                                     \
    } while (0)

#define EXPECT(call, status) CHECK((call) == (status))

static int contains(const char *haystack, const char *needle) { return strstr(haystack, needle) != NULL; }

/* A double's 64 bits, so that C and Rust print exactly the same text. */
static uint64_t bits(double v) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

static vp4d_cluster_desc desc_for(uint32_t method, uint32_t size, uint32_t clusters) {
    vp4d_cluster_desc d;
    memset(&d, 0xAB, sizeof d); /* desc_init must overwrite all of it */
    EXPECT(INIT(vp4d_cluster_desc_init, &d), VP4D_STATUS_OK);
    CHECK(d.struct_size == sizeof d && d.method == VP4D_CLUSTER_SHARED_POINTS && d.has_ground == 0);
    CHECK(d.size == 0 && d.clusters == 0 && d.seed == 0 && d.reserved == 0 && d.ground[3] == 0.0);
    d.method = method;
    d.size = size;
    d.clusters = clusters;
    d.seed = 7;
    return d;
}

/* The ids of one group, in a malloc'ed array (the caller frees it); NULL
 * on failure. Asks for the length first, as hosts do. */
static uint32_t *group_ids(const vp4d_grouping *g, uint32_t index, size_t *n) {
    size_t len = 0;
    uint32_t *ids;
    vp4d_status s = vp4d_grouping_get_group(g, index, NULL, 0, &len);
    CHECK(s == VP4D_STATUS_OK || s == VP4D_STATUS_BUFFER_TOO_SMALL);
    ids = malloc((len ? len : 1) * sizeof *ids);
    if (!ids) return NULL;
    EXPECT(vp4d_grouping_get_group(g, index, ids, len, n), VP4D_STATUS_OK);
    CHECK(*n == len);
    return ids;
}

static void print_ids(const uint32_t *ids, size_t n) {
    size_t i;
    for (i = 0; i < n; i++) printf(" %" PRIu32, ids[i]);
    printf("\n");
}

/* Runs one method and prints its groups, medoids and measures. */
static void print_grouping(const vp4d_image_model *model, uint32_t method, uint32_t size, uint32_t clusters) {
    vp4d_cluster_desc d = desc_for(method, size, clusters);
    vp4d_grouping *g = NULL;
    vp4d_grouping_info info;
    char target[32];
    uint32_t i, medoids[64];
    size_t n = 0;
    snprintf(target, sizeof target, size ? "size=%" PRIu32 : "clusters=%" PRIu32, size ? size : clusters);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_OK);
    if (!g) {
        fprintf(stderr, "%s %s: %s\n", METHOD_NAMES[method], target, vp4d_last_error_message());
        return;
    }
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT(vp4d_grouping_get_info(g, &info), VP4D_STATUS_OK);
    CHECK(info.method == method && info.reserved == 0);
    for (i = 0; i < info.groups; i++) {
        uint32_t *ids = group_ids(g, i, &n);
        if (!ids) continue;
        CHECK(size == 0 || n == size);
        printf("group %s %s %" PRIu32, METHOD_NAMES[method], target, i);
        print_ids(ids, n);
        free(ids);
    }
    EXPECT(vp4d_grouping_get_medoids(g, medoids, 64, &n), VP4D_STATUS_OK);
    CHECK(n == (info.has_medoids ? info.groups : 0));
    printf("medoids %s %s", METHOD_NAMES[method], target);
    print_ids(medoids, n);
    printf("quality %s %s groups=%" PRIu32 " medoids=%" PRIu32 " shared=%" PRIu32 ":%016" PRIx64
           " angle=%016" PRIx64 " overlap=%" PRIu32 ":%016" PRIx64 " no_group=%" PRIu32 " several=%" PRIu32
           " ground=%" PRIu32 ":%016" PRIx64 ",%016" PRIx64 ",%016" PRIx64 ",%016" PRIx64 "\n",
           METHOD_NAMES[method], target, info.groups, info.has_medoids, info.has_shared_points,
           bits(info.mean_shared_points), bits(info.mean_view_angle_deg), info.has_footprint_overlap,
           bits(info.mean_footprint_overlap), info.images_in_no_group, info.images_in_several_groups,
           info.has_ground, bits(info.ground[0]), bits(info.ground[1]), bits(info.ground[2]),
           bits(info.ground[3]));
    vp4d_grouping_free(g);
}

static void test_loading(const char *path) {
    vp4d_image_model *m = (vp4d_image_model *)0x1; /* must stay untouched on failure */
    vp4d_image_model_info info;
    EXPECT(vp4d_image_model_load(NULL, &m), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "path is NULL") == 0);
    EXPECT(vp4d_image_model_load(path, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "out is NULL") == 0);
    EXPECT(vp4d_image_model_load("/nonexistent/sparse/0", &m), VP4D_STATUS_IO);
    CHECK(contains(vp4d_last_error_message(), "/nonexistent/sparse/0"));
    EXPECT(vp4d_image_model_load("/", &m), VP4D_STATUS_IO);
    CHECK(contains(vp4d_last_error_message(), "no COLMAP model here"));
    CHECK(m == (vp4d_image_model *)0x1);
    info.struct_size = 4;
    info.images = 77;
    EXPECT(vp4d_image_model_get_info(NULL, &info), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "model is NULL") == 0);
    vp4d_image_model_free(NULL);
    vp4d_grouping_free(NULL);
    EXPECT(vp4d_cluster_desc_init(NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "desc is NULL") == 0);
    CHECK(info.images == 77);
}

/* Argument errors of the model, the desc and the grouping queries. */
static void test_argument_errors(const vp4d_image_model *model, uint32_t images) {
    vp4d_grouping *const sentinel = (vp4d_grouping *)0x1;
    vp4d_grouping *g = sentinel;
    vp4d_image_model_info minfo;
    vp4d_grouping_info info;
    vp4d_cluster_desc d = desc_for(VP4D_CLUSTER_SHARED_POINTS, 4, 0);
    uint32_t ids[8] = {99, 99, 99, 99, 99, 99, 99, 99};
    size_t len = 12345;

    minfo.struct_size = 4;
    minfo.images = 77;
    EXPECT(vp4d_image_model_get_info(model, &minfo), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "info.struct_size = 4: expected at least 24"));
    CHECK(minfo.images == 77);
    EXPECT(vp4d_image_model_get_info(model, NULL), VP4D_STATUS_NULL_ARGUMENT);

    EXPECT(vp4d_cluster_run(NULL, &d, &g), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "model is NULL") == 0);
    EXPECT(vp4d_cluster_run(model, NULL, &g), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "desc is NULL") == 0);
    EXPECT(vp4d_cluster_run(model, &d, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "out is NULL") == 0);

    d.struct_size = 8;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.struct_size = 8: expected at least 64"));
    d = desc_for(4, 4, 0);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.method = 4: expected VP4D_CLUSTER_SEQUENCE"));
    d = desc_for(VP4D_CLUSTER_GRID, 4, 3);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.size = 4 and desc.clusters = 3: set exactly one"));
    d = desc_for(VP4D_CLUSTER_GRID, 0, 0);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.size = 0 and desc.clusters = 0"));
    d = desc_for(VP4D_CLUSTER_SEQUENCE, images + 1, 0);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.size = "));
    d = desc_for(VP4D_CLUSTER_RAY_GROUND, 0, images + 1);
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.clusters = "));
    d = desc_for(VP4D_CLUSTER_GRID, 4, 0);
    d.has_ground = 1;
    d.ground[2] = 1.0;
    d.ground[1] = NAN;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.ground[1] = NaN"));
    d.ground[1] = 0.0;
    d.ground[2] = 0.0;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.ground = 0,0,0,0"));
    d.has_ground = 2;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.has_ground = 2: expected 0 or 1"));
    d = desc_for(VP4D_CLUSTER_GRID, 4, 0);
    d.reserved = 3;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.reserved = 3: must be 0"));
    CHECK(g == sentinel);

    /* A given ground plane (z = 0, written as 0 x + 0 y + 2 z + 0 = 0) is
     * used, normalised. */
    d = desc_for(VP4D_CLUSTER_GRID, 4, 0);
    d.has_ground = 1;
    d.ground[2] = 2.0;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_OK);
    CHECK(g != sentinel && g != NULL);
    if (g == sentinel || g == NULL) return;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT(vp4d_grouping_get_info(g, &info), VP4D_STATUS_OK);
    CHECK(info.has_ground == 1 && info.ground[2] == 1.0 && info.ground[0] == 0.0 && info.ground[3] == 0.0);
    CHECK(info.has_medoids == 0 && info.groups > 0);

    /* Grouping queries. */
    info.struct_size = 16;
    info.groups = 4242;
    EXPECT(vp4d_grouping_get_info(g, &info), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "info.struct_size = 16: expected at least 96"));
    CHECK(info.groups == 4242);
    EXPECT(vp4d_grouping_get_info(NULL, &info), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "grouping is NULL") == 0);
    EXPECT(vp4d_grouping_get_info(g, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "info is NULL") == 0);
    info.struct_size = sizeof info;
    EXPECT(vp4d_grouping_get_info(g, &info), VP4D_STATUS_OK);

    /* Short buffers: BUFFER_TOO_SMALL with the length set, nothing written. */
    EXPECT(vp4d_grouping_get_group(g, 0, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 4);
    len = 12345;
    EXPECT(vp4d_grouping_get_group(g, 0, ids, 3, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 4 && ids[0] == 99 && ids[2] == 99);
    CHECK(strcmp(vp4d_last_error_message(), "out holds 3 image ids, 4 are needed") == 0);
    EXPECT(vp4d_grouping_get_group(g, 0, ids, 8, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "len is NULL") == 0);
    EXPECT(vp4d_grouping_get_group(NULL, 0, ids, 8, &len), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(ids[0] == 99);
    /* Out-of-range groups: OUT_OF_RANGE, *len untouched. */
    len = 12345;
    EXPECT(vp4d_grouping_get_group(g, info.groups, ids, 8, &len), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(len == 12345 && ids[0] == 99);
    CHECK(contains(vp4d_last_error_message(), "index = "));
    EXPECT(vp4d_grouping_get_group(g, 0xFFFFFFFFu, ids, 8, &len), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(len == 12345);
    EXPECT(vp4d_grouping_get_group(g, 0, ids, 8, &len), VP4D_STATUS_OK);
    CHECK(len == 4 && ids[4] == 99);
    /* No medoids: OK with an empty list (a NULL buffer is fine). */
    len = 12345;
    EXPECT(vp4d_grouping_get_medoids(g, NULL, 0, &len), VP4D_STATUS_OK);
    CHECK(len == 0);
    EXPECT(vp4d_grouping_get_medoids(g, NULL, 0, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_grouping_get_medoids(NULL, NULL, 0, &len), VP4D_STATUS_NULL_ARGUMENT);
    vp4d_grouping_free(g);

    /* Medoids, short. */
    memset(ids, 0, sizeof ids);
    ids[0] = ids[1] = ids[3] = 99;
    d = desc_for(VP4D_CLUSTER_SHARED_POINTS, 0, 3);
    g = NULL;
    EXPECT(vp4d_cluster_run(model, &d, &g), VP4D_STATUS_OK);
    len = 0;
    EXPECT(vp4d_grouping_get_medoids(g, ids, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 3 && ids[0] == 99 && ids[1] == 99);
    EXPECT(vp4d_grouping_get_medoids(g, ids, 3, &len), VP4D_STATUS_OK);
    CHECK(len == 3 && ids[3] == 99);
    vp4d_grouping_free(g);
}

/* Four threads cluster one shared model at once and must all get what the
 * main thread got. */
typedef struct {
    const vp4d_image_model *model;
    uint32_t ids[64];
    size_t n;
    vp4d_status status;
} thread_job;

static void *cluster_thread(void *arg) {
    thread_job *job = arg;
    vp4d_cluster_desc d;
    vp4d_grouping *g = NULL;
    vp4d_grouping_info info;
    uint32_t i;
    size_t len = 0;
    job->n = 0;
    job->status = INIT(vp4d_cluster_desc_init, &d);
    d.size = 4;
    d.seed = 7;
    if (job->status == VP4D_STATUS_OK) job->status = vp4d_cluster_run(job->model, &d, &g);
    if (job->status != VP4D_STATUS_OK) return NULL;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    job->status = vp4d_grouping_get_info(g, &info);
    for (i = 0; i < info.groups && job->status == VP4D_STATUS_OK; i++) {
        job->status = vp4d_grouping_get_group(g, i, job->ids + job->n, 64 - job->n, &len);
        job->n += len;
    }
    vp4d_grouping_free(g);
    return NULL;
}

static void test_threads(const vp4d_image_model *model) {
    thread_job jobs[5];
    pthread_t threads[4];
    int t;
    for (t = 0; t < 5; t++) jobs[t].model = model;
    cluster_thread(&jobs[4]);
    EXPECT(jobs[4].status, VP4D_STATUS_OK);
    for (t = 0; t < 4; t++) CHECK(pthread_create(&threads[t], NULL, cluster_thread, &jobs[t]) == 0);
    for (t = 0; t < 4; t++) {
        CHECK(pthread_join(threads[t], NULL) == 0);
        EXPECT(jobs[t].status, VP4D_STATUS_OK);
        CHECK(jobs[t].n == jobs[4].n && jobs[t].n > 0);
        CHECK(memcmp(jobs[t].ids, jobs[4].ids, jobs[4].n * sizeof(uint32_t)) == 0);
    }
}

int main(int argc, char **argv) {
    static const char *const SOURCES[3] = {"colmap-text", "colmap-binary", "csv"};
    vp4d_image_model *model = NULL;
    vp4d_image_model_info info;
    vp4d_grouping *kept = NULL;
    vp4d_cluster_desc d;
    uint32_t method, *ids;
    size_t n = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: %s MODEL\n", argv[0]);
        return 2;
    }
    test_loading(argv[1]);
    EXPECT(vp4d_image_model_load(argv[1], &model), VP4D_STATUS_OK);
    if (!model) {
        fprintf(stderr, "cannot load %s: %s\n", argv[1], vp4d_last_error_message());
        return 1;
    }
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT(vp4d_image_model_get_info(model, &info), VP4D_STATUS_OK);
    CHECK(info.source <= VP4D_MODEL_SOURCE_CSV && info.images > 0);
    printf("model %s %" PRIu32 " %" PRIu32 " %" PRIu64 "\n", SOURCES[info.source % 3], info.images, info.cameras,
           info.points);

    for (method = 0; method < 4; method++) print_grouping(model, method, 4, 0);
    for (method = 0; method < 4; method++) print_grouping(model, method, 0, 3);

    test_argument_errors(model, info.images);
    test_threads(model);

    /* A grouping outlives its model. */
    d = desc_for(VP4D_CLUSTER_RAY_GROUND, 4, 0);
    EXPECT(vp4d_cluster_run(model, &d, &kept), VP4D_STATUS_OK);
    vp4d_image_model_free(model);
    if (kept) {
        ids = group_ids(kept, 0, &n);
        CHECK(ids != NULL && n == 4);
        free(ids);
        vp4d_grouping_free(kept);
    }

    if (failures) {
        fprintf(stderr, "%d C cluster checks failed\n", failures);
        return 1;
    }
    printf("all C cluster checks passed\n");
    return 0;
}
