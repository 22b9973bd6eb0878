/* The C harness of vp4d's ABI: every entry point, its negative cases, struct
 * layouts, 8 threads on one world. Built by tests/c_abi.rs with
 * cc -std=c99 -Wall -Wextra -Wpedantic -Werror, linked statically and
 * dynamically. Usage: harness SCENARIO.yaml OUT.txt
 * OUT.txt receives the plan (trajectories and rewards) for the Rust side to
 * compare with its own plan of the same scenario.
 * VP4D_HARNESS_GPU: "ok" (the GPU backend must open; its counts are printed
 * as "gpu T ACTOR FACE PIXELS" lines for the Rust side), "unsupported" (it
 * must fail with UNSUPPORTED) or unset (not tried, e.g. under valgrind). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vp4d.h"

/* A test hook the library exports but the header leaves out on purpose
 * (cbindgen.toml, [export] exclude): it panics inside the boundary and must
 * return VP4D_STATUS_PANIC. Declared here, the one place that calls it, so
 * that hosts never see it as API. */
vp4d_status vp4d_test_panic(void);

/* C99 has no _Static_assert: a negative array size fails the build. */
#define STATIC_ASSERT(cond, name) typedef char static_assert_##name[(cond) ? 1 : -1]
STATIC_ASSERT(sizeof(vp4d_pose) == 32, pose_size);
STATIC_ASSERT(sizeof(vp4d_pose2) == 24, pose2_size);
STATIC_ASSERT(sizeof(vp4d_face_coverage) == 24, face_coverage_size);
STATIC_ASSERT(offsetof(vp4d_face_coverage, pixels) == 8, face_coverage_pixels);
STATIC_ASSERT(sizeof(vp4d_world_info_t) == 48, world_info_size);
STATIC_ASSERT(offsetof(vp4d_world_info_t, cell_size) == 32, world_info_cell_size);
STATIC_ASSERT(sizeof(vp4d_coverage_desc) == 24, coverage_desc_size);
STATIC_ASSERT(offsetof(vp4d_coverage_desc, render_scale) == 16, coverage_desc_scale);
STATIC_ASSERT(sizeof(vp4d_plan_summary_t) == 56, plan_summary_size);
STATIC_ASSERT(offsetof(vp4d_plan_summary_t, conflict_events) == VP4D_PLAN_SUMMARY_SIZE_V1, plan_summary_v1);
STATIC_ASSERT(offsetof(vp4d_plan_summary_t, mean_view_reward) == 16, plan_summary_mean);
STATIC_ASSERT(sizeof(vp4d_actor_desc) == 56, actor_desc_size);
STATIC_ASSERT(offsetof(vp4d_actor_desc, length) == 16, actor_desc_length);
STATIC_ASSERT(sizeof(vp4d_drone_desc) == 104, drone_desc_size);
STATIC_ASSERT(offsetof(vp4d_drone_desc, start) == 16, drone_desc_start);
STATIC_ASSERT(offsetof(vp4d_plan_desc, stationary_bonus) == 24, plan_desc_bonus);
STATIC_ASSERT(offsetof(vp4d_plan_desc, progress) == 40, plan_desc_progress);
STATIC_ASSERT(sizeof(vp4d_plan_desc) == 80, plan_desc_size);
STATIC_ASSERT(offsetof(vp4d_plan_desc, time_budget_seconds) == VP4D_PLAN_DESC_SIZE_V1, plan_desc_v1);
STATIC_ASSERT(sizeof(vp4d_trajectory_desc) == 80, trajectory_desc_size);
STATIC_ASSERT(offsetof(vp4d_trajectory_desc, poses) == 56, trajectory_desc_poses);
STATIC_ASSERT(offsetof(vp4d_world_info_t, set_triangles) == 28, world_info_set_triangles);
STATIC_ASSERT(sizeof(vp4d_mesh_actor_desc) == 88, mesh_actor_desc_size);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, vertices) == 8, mesh_actor_desc_vertices);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, steps) == 64, mesh_actor_desc_steps);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, name) == 80, mesh_actor_desc_name);
STATIC_ASSERT(sizeof(vp4d_replanner_desc) == 48, replanner_desc_size);
STATIC_ASSERT(offsetof(vp4d_replanner_desc, budget_ms) == 24, replanner_desc_budget);
STATIC_ASSERT(sizeof(vp4d_replanner_info_t) == 80, replanner_info_size);
STATIC_ASSERT(offsetof(vp4d_replanner_info_t, time) == 32, replanner_info_time);
STATIC_ASSERT(offsetof(vp4d_replanner_info_t, views_rendered) == 56, replanner_info_views);
STATIC_ASSERT(offsetof(vp4d_replanner_info_t, view_reward) == 72, replanner_info_reward);

static int failures = 0;

#define CHECK(cond)                                                                        \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            fprintf(stderr, "%s:%d: check failed: %s (last error: %s)\n", __FILE__, __LINE__, \
                    #cond, vp4d_last_error_message());                                     \
            failures++;                                                                    \
        }                                                                                  \
    } while (0)

#define EXPECT(call, status) CHECK((call) == (status))

static int contains(const char *haystack, const char *needle) { return strstr(haystack, needle) != NULL; }

static void test_versions_and_errors(void) {
    char small[4];
    char buf[256];
    size_t len = 0;
    CHECK(vp4d_abi_version() == VP4D_ABI_VERSION);
    CHECK(strcmp(vp4d_version_string(), "0.2.0") == 0);
    CHECK(strcmp(vp4d_status_str(VP4D_STATUS_PARSE), "VP4D_STATUS_PARSE") == 0);
    CHECK(strcmp(vp4d_status_str(12345), "VP4D_STATUS_UNKNOWN") == 0);
    /* A panic inside becomes a status with a message; nothing unwinds into C. */
    EXPECT(vp4d_test_panic(), VP4D_STATUS_PANIC);
    CHECK(contains(vp4d_last_error_message(), "panic"));
    EXPECT(vp4d_last_error_copy(small, sizeof small, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == strlen(vp4d_last_error_message()) + 1);
    EXPECT(vp4d_last_error_copy(buf, sizeof buf, &len), VP4D_STATUS_OK);
    CHECK(contains(buf, "vp4d_test_panic"));
    EXPECT(vp4d_last_error_copy(buf, sizeof buf, NULL), VP4D_STATUS_NULL_ARGUMENT);
}

static void test_world_loading(const char *path) {
    vp4d_world *w = (vp4d_world *)0x1; /* must stay untouched on failure */
    vp4d_world_info_t info;
    EXPECT(vp4d_world_load(NULL, &w), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(w == (vp4d_world *)0x1);
    EXPECT(vp4d_world_load(path, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_load("/nonexistent/x.yaml", &w), VP4D_STATUS_IO);
    CHECK(contains(vp4d_last_error_message(), "x.yaml"));
    CHECK(w == (vp4d_world *)0x1);
    {
        const char *bad = "format: vp4d-scenario\nversion: 1\ntime: {horizon: 0, step: 1}\n";
        EXPECT(vp4d_world_load_from_memory(bad, strlen(bad), VP4D_FORMAT_YAML, &w), VP4D_STATUS_PARSE);
        CHECK(contains(vp4d_last_error_message(), "missing field"));
        EXPECT(vp4d_world_load_from_memory(bad, strlen(bad), 99, &w), VP4D_STATUS_INVALID_ARGUMENT);
        EXPECT(vp4d_world_load_from_memory(NULL, 0, VP4D_FORMAT_YAML, &w), VP4D_STATUS_NULL_ARGUMENT);
    }
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    CHECK(strcmp(vp4d_last_error_message(), "") == 0);
    memset(&info, 0, sizeof info);
    EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_INVALID_ARGUMENT); /* struct_size not set */
    CHECK(contains(vp4d_last_error_message(), "info.struct_size = 0") &&
          contains(vp4d_last_error_message(), "sizeof(vp4d_world_info_t)"));
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.actors == 2 && info.faces == 24 && info.drones == 4 && info.steps == 15);
    CHECK(info.map_nx == 30 && info.map_ny == 30 && info.cell_size == 1.0);
    EXPECT(vp4d_world_info(NULL, &info), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_info(w, NULL), VP4D_STATUS_NULL_ARGUMENT);
    vp4d_world_free(w);
    vp4d_world_free(NULL);
}

static void test_builder(void) {
    double heights[36];
    vp4d_world_builder *b = NULL;
    vp4d_world *w = NULL;
    vp4d_actor_desc actor;
    vp4d_drone_desc drone;
    vp4d_pose2 traj[3] = {{1.5, 1.5, 0.0}, {1.6, 1.5, 0.0}, {1.7, 1.5, 0.0}};
    vp4d_world_info_t info;
    int i;
    for (i = 0; i < 36; i++) heights[i] = 0.0;
    heights[3 * 6 + 2] = 6.0; /* cell (x = 3, y = 2): x-major */
    EXPECT(vp4d_world_builder_new(NULL, 6, 6, 1.0, 0.0, 0.0, 3, 1.0, &b), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_builder_new(heights, 6, 6, -1.0, 0.0, 0.0, 3, 1.0, &b), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "height_map.cell_size"));
    EXPECT(vp4d_world_builder_new(heights, 6, 6, 1.0, 0.0, 0.0, 3, 1.0, &b), VP4D_STATUS_OK);
    memset(&actor, 0, sizeof actor);
    actor.struct_size = sizeof actor;
    actor.shape = VP4D_SHAPE_CYLINDER;
    actor.faces_or_sides = 8;
    actor.radius = 0.35;
    actor.height = 1.8;
    EXPECT(vp4d_world_builder_add_actor(b, &actor, NULL, 3), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_builder_add_actor(b, &actor, traj, 3), VP4D_STATUS_OK);
    memset(&drone, 0, sizeof drone);
    drone.struct_size = sizeof drone;
    drone.width = 640;
    drone.height = 480;
    drone.focal_px = 500.0;
    drone.tilt = 1.2;
    drone.start.x = 3.5; /* inside the 6 m cell (3, 2): rejected at build */
    drone.start.y = 2.5;
    drone.start.z = 5.0;
    drone.max_speed = 1.0;
    drone.max_yaw_rate = 1.0;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(b, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "drones[0].start") && contains(vp4d_last_error_message(), "obstacle"));
    CHECK(w == NULL);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_INVALID_ARGUMENT); /* used up */
    vp4d_world_builder_free(b);
    /* Again, with the drone in a free cell. */
    EXPECT(vp4d_world_builder_new(heights, 6, 6, 1.0, 0.0, 0.0, 3, 1.0, &b), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_add_actor(b, &actor, traj, 3), VP4D_STATUS_OK);
    drone.start.x = 4.5;
    drone.start.y = 4.5;
    drone.start.yaw = -2.3;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_OK);
    vp4d_world_builder_free(b);
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.actors == 1 && info.faces == 10 && info.drones == 1 && info.steps == 3);
    vp4d_world_free(w);
    vp4d_world_builder_free(NULL);
}

/* A bridge deck (an axis-aligned slab: 8 corners, 12 triangles) over
 * x in [4, 8) of a 12 x 3 corridor, a pyramid mesh actor with face groups
 * and rigid placements beyond it, a drone that must fly under the deck.
 * The same world is built in Rust by tests/mesh_abi.rs. */
static const uint32_t SLAB_QUADS[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                          {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};

static void test_meshes(void) {
    double heights[36], deck[24], bad[24], pyramid[15], placements[7 * 12];
    uint32_t ix[36], bad_ix[36];
    uint32_t pyramid_ix[18] = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2};
    uint32_t face_ids[6] = {0, 1, 2, 3, 4, 4};
    vp4d_pose2 ground[12];
    vp4d_world_builder *b = NULL;
    vp4d_world *w = NULL;
    vp4d_plan *p = NULL;
    vp4d_mesh_actor_desc actor;
    vp4d_drone_desc drone;
    vp4d_world_info_t info;
    vp4d_pose poses[12];
    size_t len = 0;
    int i, k;
    for (i = 0; i < 36; i++) heights[i] = 0.0;
    for (k = 0; k < 8; k++) {
        deck[3 * k] = (k & 1) ? 8.0 : 4.0;
        deck[3 * k + 1] = (k & 2) ? 3.5 : -0.5;
        deck[3 * k + 2] = (k & 4) ? 4.5 : 4.0;
    }
    for (k = 0; k < 6; k++) {
        const uint32_t *q = SLAB_QUADS[k];
        uint32_t t[6];
        t[0] = q[0], t[1] = q[1], t[2] = q[2], t[3] = q[0], t[4] = q[2], t[5] = q[3];
        for (i = 0; i < 6; i++) ix[6 * k + i] = t[i];
    }
    EXPECT(vp4d_world_builder_new(heights, 12, 3, 1.0, 0.0, 0.0, 12, 1.0, &b), VP4D_STATUS_OK);

    /* Occluder meshes: every bad input refused with its field and value. */
    EXPECT(vp4d_world_builder_add_mesh(NULL, "deck", deck, 8, ix, 12), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", NULL, 8, ix, 12), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "vertices is NULL") == 0);
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, NULL, 12), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "indices is NULL") == 0);
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, ix, 0), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "triangle_count = 0"));
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 0, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "vertex_count = 0"));
    memcpy(bad, deck, sizeof bad);
    bad[13] = NAN;
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", bad, 8, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "vertices[13] = NaN") && contains(vp4d_last_error_message(), "vertex 4, y"));
    bad[13] = INFINITY;
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", bad, 8, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "vertices[13] = inf"));
    memcpy(bad_ix, ix, sizeof bad_ix);
    bad_ix[7] = 8;
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, bad_ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "indices[7] = 8") && contains(vp4d_last_error_message(), "out of range"));
    /* Huge counts are refused before the (short) arrays are read: valgrind
     * would report a read past them. */
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, ix, (size_t)VP4D_MAX_SET_TRIANGLES + 1),
           VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "triangle_count = 16777217"));
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, ix, (size_t)-1), VP4D_STATUS_INVALID_ARGUMENT);
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, (size_t)-1, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "vertex_count = "));
    EXPECT(vp4d_world_builder_add_mesh(b, "\xff", deck, 8, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "name is not UTF-8"));
    EXPECT(vp4d_world_builder_add_mesh(b, "deck", deck, 8, ix, 12), VP4D_STATUS_OK);
    /* The limit holds over all meshes of a builder. */
    EXPECT(vp4d_world_builder_add_mesh(b, NULL, deck, 8, ix, VP4D_MAX_SET_TRIANGLES), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "holds 12 set triangles"));

    /* A mesh actor: a 0.6 m square pyramid 1.8 m tall, its base one face. */
    for (k = 0; k < 4; k++) {
        pyramid[3 * k] = (k == 1 || k == 2) ? 0.3 : -0.3;
        pyramid[3 * k + 1] = (k >= 2) ? 0.3 : -0.3;
        pyramid[3 * k + 2] = 0.0;
    }
    pyramid[12] = 0.0, pyramid[13] = 0.0, pyramid[14] = 1.8;
    for (k = 0; k < 12; k++) {
        double yaw = 0.2 * k;
        double *r = &placements[7 * k];
        r[0] = 10.5, r[1] = 1.5, r[2] = 0.0;
        r[3] = 0.0, r[4] = 0.0, r[5] = sin(yaw / 2), r[6] = cos(yaw / 2);
        ground[k].x = 10.5, ground[k].y = 1.5, ground[k].yaw = yaw;
    }
    EXPECT(vp4d_mesh_actor_desc_init(NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_mesh_actor_desc_init(&actor), VP4D_STATUS_OK);
    CHECK(actor.struct_size == sizeof actor && actor.placements == NULL && actor.face_ids == NULL);
    EXPECT(vp4d_world_builder_add_mesh_actor(b, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT); /* no triangles */
    CHECK(contains(vp4d_last_error_message(), "desc.triangle_count = 0"));
    actor.vertices = pyramid;
    actor.vertex_count = 5;
    actor.indices = pyramid_ix;
    actor.triangle_count = 6;
    actor.face_ids = face_ids;
    actor.steps = 12;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_NULL_ARGUMENT); /* no poses */
    CHECK(contains(vp4d_last_error_message(), "desc.poses and desc.placements are both NULL"));
    actor.poses = ground;
    actor.placements = placements;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT); /* both */
    actor.poses = NULL;
    actor.struct_size = 4;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "sizeof(vp4d_mesh_actor_desc)"));
    actor.struct_size = sizeof actor;
    pyramid_ix[5] = 5;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.indices[5] = 5"));
    pyramid_ix[5] = 4;
    pyramid[7] = NAN;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.vertices[7] = NaN"));
    pyramid[7] = 0.3;
    face_ids[4] = 5, face_ids[5] = 5;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "face 4 has no triangle"));
    face_ids[5] = 6;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.face_ids[5] = 6"));
    face_ids[4] = 4, face_ids[5] = 4;
    placements[7 * 3 + 6] = 0.5;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "step 3 must be a unit quaternion"));
    placements[7 * 3 + 6] = cos(0.3);
    placements[7 * 2 + 1] = NAN;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.placements[15] = NaN") &&
          contains(vp4d_last_error_message(), "(step 2, y)"));
    placements[7 * 2 + 1] = 1.5;
    actor.triangle_count = (size_t)VP4D_MAX_MESH_ACTOR_TRIANGLES + 1;
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.triangle_count = 1048577"));
    actor.triangle_count = 6;
    actor.name = "pyramid";
    EXPECT(vp4d_world_builder_add_mesh_actor(b, &actor), VP4D_STATUS_OK);

    memset(&drone, 0, sizeof drone);
    drone.struct_size = sizeof drone;
    drone.width = 640;
    drone.height = 480;
    drone.focal_px = 500.0;
    drone.tilt = 1.2;
    drone.start.x = 0.5;
    drone.start.y = 1.5;
    drone.start.z = 3.0;
    drone.max_speed = 1.5;
    drone.max_yaw_rate = 1.6;
    drone.safety_radius = 0.4;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_add_mesh(b, "late", deck, 8, ix, 12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "already built"));
    vp4d_world_builder_free(b);
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.set_triangles == 12 && info.actors == 1 && info.faces == 5 && info.steps == 12);
    EXPECT(vp4d_plan_run(w, NULL, &p), VP4D_STATUS_OK);
    EXPECT(vp4d_plan_trajectory(p, 0, poses, 12, &len), VP4D_STATUS_OK);
    CHECK(len == 12);
    vp4d_plan_free(p);
    vp4d_world_free(w);
}

typedef struct {
    const vp4d_coverage *engine;
    vp4d_pose pose;
    uint32_t t;
    double total;
    int status;
} query_job;

static void *run_query(void *arg) {
    query_job *job = (query_job *)arg;
    vp4d_face_coverage faces[64];
    size_t len = 0, k;
    int round;
    job->total = 0.0;
    for (round = 0; round < 20; round++) {
        double total = 0.0;
        job->status = vp4d_coverage_query(job->engine, 1, job->t, &job->pose, faces, 64, &len);
        if (job->status != VP4D_STATUS_OK) return NULL;
        for (k = 0; k < len; k++) total += faces[k].pixels;
        if (round > 0 && total != job->total) job->status = -1;
        job->total = total;
    }
    return NULL;
}

static void test_coverage(const char *path) {
    vp4d_world *w = NULL;
    vp4d_coverage *e = NULL;
    vp4d_coverage_desc desc;
    vp4d_face_coverage faces[64];
    vp4d_pose pose = {15.5, 1.5, 5.0, 1.5707963267948966};
    vp4d_pose nan_pose = {NAN, 1.5, 5.0, 0.0};
    vp4d_pose batch[3];
    uint32_t steps[3] = {0, 1, 2};
    double pixels[3 * 24];
    size_t len = 0, k;
    double total = 0.0;
    query_job jobs[8];
    pthread_t threads[8];
    int i;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    EXPECT(vp4d_coverage_desc_init(&desc), VP4D_STATUS_OK);
    CHECK(desc.struct_size == sizeof desc && desc.threads == 0 && desc.render_scale == 0.0);
    {
        const char *mode = getenv("VP4D_HARNESS_GPU");
        char name[256];
        desc.backend = VP4D_BACKEND_GPU;
        if (mode && strcmp(mode, "unsupported") == 0) {
            EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_UNSUPPORTED);
            CHECK(contains(vp4d_last_error_message(), "gpu"));
        } else if (mode && strcmp(mode, "ok") == 0) {
            uint32_t t;
            EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_OK);
            EXPECT(vp4d_coverage_backend_name(e, name, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
            CHECK(len > 5);
            EXPECT(vp4d_coverage_backend_name(e, name, sizeof name, &len), VP4D_STATUS_OK);
            CHECK(strncmp(name, "gpu: ", 5) == 0 && strlen(name) + 1 == len);
            for (t = 0; t < 3; t++) {
                EXPECT(vp4d_coverage_query(e, 0, t, &pose, faces, 64, &len), VP4D_STATUS_OK);
                for (k = 0; k < len; k++) {
                    printf("gpu %u %u %u %.17g\n", t, faces[k].actor, faces[k].face, faces[k].pixels);
                }
            }
            vp4d_coverage_free(e);
            e = NULL;
        }
        EXPECT(vp4d_coverage_backend_name(NULL, name, sizeof name, &len), VP4D_STATUS_NULL_ARGUMENT);
    }
    desc.backend = 99;
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.backend = 99"));
    desc.backend = VP4D_BACKEND_CPU;
    desc.render_scale = 3.0;
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "render_scale"));
    desc.render_scale = 0.0;
    EXPECT(vp4d_coverage_new(NULL, &desc, &e), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_OK);
    {
        char name[8];
        EXPECT(vp4d_coverage_backend_name(e, name, sizeof name, &len), VP4D_STATUS_OK);
        CHECK(strcmp(name, "cpu") == 0 && len == 4);
    }
    EXPECT(vp4d_coverage_query(e, 0, 0, &pose, faces, 64, &len), VP4D_STATUS_OK);
    CHECK(len > 0);
    for (k = 0; k < len; k++) {
        CHECK(faces[k].pixels > 0.0 && faces[k].ppa > 0.0 && faces[k].actor < 2 && faces[k].face < 12);
        total += faces[k].pixels;
    }
    /* Too small: the required count is reported, nothing written. */
    faces[0].actor = 77;
    EXPECT(vp4d_coverage_query(e, 0, 0, &pose, faces, 1, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len > 1 && faces[0].actor == 77);
    EXPECT(vp4d_coverage_query(e, 9, 0, &pose, faces, 64, &len), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_coverage_query(e, 0, 99, &pose, faces, 64, &len), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_coverage_query(e, 0, 0, &nan_pose, faces, 64, &len), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "pose[0]"));
    EXPECT(vp4d_coverage_query(e, 0, 0, NULL, faces, 64, &len), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_coverage_query(e, 0, 0, &pose, faces, 64, NULL), VP4D_STATUS_NULL_ARGUMENT);
    /* Batch: the same pose three times at three steps; step 0 equals the single query. */
    for (i = 0; i < 3; i++) batch[i] = pose;
    len = 7;
    EXPECT(vp4d_coverage_query_batch(e, 9, batch, steps, 3, pixels, 3 * 24, &len), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(len == 7);
    EXPECT(vp4d_coverage_query_batch(e, 0, batch, steps, 3, pixels, 10, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 3 * 24);
    EXPECT(vp4d_coverage_query_batch(e, 0, batch, steps, 3, pixels, 3 * 24, &len), VP4D_STATUS_OK);
    {
        double first = 0.0;
        for (k = 0; k < 24; k++) first += pixels[k];
        CHECK(first == total);
    }
    /* Eight threads on one world and one engine: the same answers as serial. */
    for (i = 0; i < 8; i++) {
        jobs[i].engine = e;
        jobs[i].pose.x = 12.5 + (double)(i % 4);
        jobs[i].pose.y = 2.5;
        jobs[i].pose.z = 5.0;
        jobs[i].pose.yaw = 1.3;
        jobs[i].t = (uint32_t)(i % 3);
        CHECK(pthread_create(&threads[i], NULL, run_query, &jobs[i]) == 0);
    }
    for (i = 0; i < 8; i++) {
        query_job serial = jobs[i];
        CHECK(pthread_join(threads[i], NULL) == 0);
        CHECK(jobs[i].status == VP4D_STATUS_OK);
        run_query(&serial);
        CHECK(serial.status == VP4D_STATUS_OK && serial.total == jobs[i].total);
    }
    vp4d_coverage_free(e);
    vp4d_coverage_free(NULL);
    vp4d_world_free(w);
}

static int progress_calls = 0;
static int32_t count_progress(void *user, double fraction) {
    (void)user;
    CHECK(fraction >= 0.0 && fraction <= 1.0);
    progress_calls++;
    return 1;
}
static int32_t cancel_progress(void *user, double fraction) {
    (void)fraction;
    *(int *)user += 1;
    return 0;
}

static void test_plan(const char *path, FILE *out) {
    vp4d_world *w = NULL;
    vp4d_plan *p = NULL;
    vp4d_plan_desc desc;
    vp4d_plan_summary_t summary;
    vp4d_pose poses[64];
    vp4d_pose all[4 * 15];
    double rewards[64];
    size_t len = 0, json_len = 0, k;
    char tiny[8];
    char *json;
    int cancelled = 0;
    uint32_t d;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    EXPECT(vp4d_plan_desc_init(&desc), VP4D_STATUS_OK);
    desc.progress = cancel_progress;
    desc.user = &cancelled;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_CANCELLED);
    CHECK(cancelled == 1 && p == NULL);
    desc.progress = count_progress;
    desc.user = NULL;
    desc.planner = 42;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_INVALID_ARGUMENT);
    /* The coordinated planner with the view search: no breaches. */
    desc.planner = VP4D_PLANNER_COORDINATED_SEARCH;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_OK);
    summary.struct_size = 0;
    EXPECT(vp4d_plan_summary(p, &summary), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "summary.struct_size = 0"));
    EXPECT(vp4d_plan_summary(p, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "summary is NULL") == 0);
    summary.struct_size = sizeof summary;
    EXPECT(vp4d_plan_summary(p, &summary), VP4D_STATUS_OK);
    CHECK(summary.drones == 4 && summary.collisions == 0 && summary.mean_view_reward > 0.0);
    vp4d_plan_free(p);
    p = NULL;
    desc.planner = VP4D_PLANNER_SEQUENTIAL;
    desc.threads = 2;
    EXPECT(vp4d_plan_run(NULL, &desc, &p), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_OK);
    CHECK(progress_calls > 0);
    summary.struct_size = sizeof summary;
    EXPECT(vp4d_plan_summary(p, &summary), VP4D_STATUS_OK);
    CHECK(summary.drones == 4 && summary.steps == 15 && summary.collisions == 0);
    CHECK(summary.mean_view_reward > 0.0 && fabs(summary.mean_view_reward_per_drone * 4 - summary.mean_view_reward) < 1e-9);
    EXPECT(vp4d_plan_view_rewards(p, rewards, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 15);
    EXPECT(vp4d_plan_view_rewards(p, rewards, 64, &len), VP4D_STATUS_OK);
    for (k = 0; k < len; k++) fprintf(out, "reward %zu %.17g\n", k, rewards[k]);
    for (d = 0; d < summary.drones; d++) {
        EXPECT(vp4d_plan_trajectory(p, d, poses, 64, &len), VP4D_STATUS_OK);
        CHECK(len == 15);
        for (k = 0; k < len; k++) {
            fprintf(out, "pose %u %zu %.17g %.17g %.17g %.17g\n", d, k, poses[k].x, poses[k].y, poses[k].z, poses[k].yaw);
            all[d * 15 + k] = poses[k];
        }
    }
    EXPECT(vp4d_plan_trajectory(p, 4, poses, 64, &len), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_plan_to_json(p, tiny, sizeof tiny, &json_len), VP4D_STATUS_BUFFER_TOO_SMALL);
    json = (char *)malloc(json_len);
    CHECK(json != NULL);
    EXPECT(vp4d_plan_to_json(p, json, json_len, &json_len), VP4D_STATUS_OK);
    CHECK(contains(json, "\"mean_view_reward_per_drone\"") && contains(json, "vp4d-plan/1"));
    free(json);
    /* Evaluating the plan's own trajectories reproduces its score. */
    {
        vp4d_plan_summary_t again;
        double again_rewards[15];
        again.struct_size = sizeof again;
        EXPECT(vp4d_evaluate(w, all, 4 * 15 - 1, NULL, 0, &again), VP4D_STATUS_INVALID_ARGUMENT);
        EXPECT(vp4d_evaluate(w, all, 4 * 15, again_rewards, 3, &again), VP4D_STATUS_BUFFER_TOO_SMALL);
        EXPECT(vp4d_evaluate(w, all, 4 * 15, again_rewards, 15, &again), VP4D_STATUS_OK);
        CHECK(again.mean_view_reward == summary.mean_view_reward && again.collisions == summary.collisions);
        for (k = 0; k < 15; k++) CHECK(again_rewards[k] == rewards[k]);
    }
    /* Each trajectory with its own camera and pitch. */
    {
        vp4d_trajectory_desc tr[4];
        vp4d_world_info_t info;
        vp4d_plan_summary_t mine;
        double mine_rewards[15], pitch[4][15];
        info.struct_size = sizeof info;
        EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_OK);
        for (d = 0; d < 4; d++) {
            EXPECT(vp4d_trajectory_desc_init(&tr[d]), VP4D_STATUS_OK);
            tr[d].drone = d;
            tr[d].poses = &all[d * 15];
            tr[d].poses_len = 15;
        }
        mine.struct_size = sizeof mine;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, mine_rewards, 15, &mine), VP4D_STATUS_OK);
        for (k = 0; k < 15; k++) CHECK(mine_rewards[k] == rewards[k]);
        CHECK(mine.drones == 4 && mine.conflict_events == 0);
        /* A gimbal pitched 0.1 rad below the horizon sees other pixels. */
        for (d = 0; d < 4; d++) {
            for (k = 0; k < 15; k++) pitch[d][k] = 0.1;
            tr[d].pitch = pitch[d];
        }
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, mine_rewards, 15, &mine), VP4D_STATUS_OK);
        CHECK(mine.mean_view_reward != summary.mean_view_reward);
        pitch[2][7] = 2.0;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_INVALID_ARGUMENT);
        CHECK(contains(vp4d_last_error_message(), "trajectories[2].poses[7].pitch"));
        pitch[2][7] = 0.1;
        /* A camera of its own: a quarter of the focal length sees more. */
        tr[0].has_camera = 1;
        tr[0].focal = 625.0;
        tr[0].width = 4000;
        tr[0].height = 3000;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_OK);
        tr[0].focal = NAN;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_INVALID_ARGUMENT);
        tr[0].has_camera = 0;
        tr[1].poses_len = 14;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_INVALID_ARGUMENT);
        tr[1].poses_len = 15;
        tr[3].drone = 9;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_OUT_OF_RANGE);
        EXPECT(vp4d_evaluate_trajectories(w, NULL, 1, NULL, 0, &mine), VP4D_STATUS_NULL_ARGUMENT);
        /* A 0.1 caller's summary: only its 40 bytes are written. */
        mine.struct_size = VP4D_PLAN_SUMMARY_SIZE_V1;
        mine.conflict_events = 12345;
        tr[3].drone = 3;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_OK);
        CHECK(mine.conflict_events == 12345 && mine.drones == 4);
        mine.struct_size = VP4D_PLAN_SUMMARY_SIZE_V1 - 8;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_INVALID_ARGUMENT);
    }
    /* The coordinated planner's budgets, and a 0.1 caller's descriptor. */
    {
        vp4d_plan *q = NULL;
        vp4d_plan_summary_t qs;
        vp4d_plan_desc old;
        EXPECT(vp4d_plan_desc_init(&desc), VP4D_STATUS_OK);
        desc.planner = VP4D_PLANNER_COORDINATED_SEARCH;
        desc.time_budget_seconds = NAN;
        EXPECT(vp4d_plan_run(w, &desc, &q), VP4D_STATUS_INVALID_ARGUMENT);
        CHECK(contains(vp4d_last_error_message(), "desc.time_budget_seconds"));
        desc.time_budget_seconds = 0.0;
        desc.focal_weight = 0.5;
        EXPECT(vp4d_plan_run(w, &desc, &q), VP4D_STATUS_INVALID_ARGUMENT);
        CHECK(contains(vp4d_last_error_message(), "desc.focal_weight"));
        desc.focal_weight = 0.0;
        desc.coordinated_nodes = 1;
        EXPECT(vp4d_plan_run(w, &desc, &q), VP4D_STATUS_OK);
        qs.struct_size = sizeof qs;
        EXPECT(vp4d_plan_summary(q, &qs), VP4D_STATUS_OK);
        CHECK(qs.coordinated_nodes_expanded <= 1 && qs.conflict_events == 0);
        vp4d_plan_free(q);
        q = NULL;
        /* Fields past a 0.1 struct_size are not read: NaN there is ignored. */
        old = desc;
        old.struct_size = VP4D_PLAN_DESC_SIZE_V1;
        old.time_budget_seconds = NAN;
        old.focal_weight = NAN;
        EXPECT(vp4d_plan_run(w, &old, &q), VP4D_STATUS_OK);
        vp4d_plan_free(q);
        q = NULL;
        old.struct_size = VP4D_PLAN_DESC_SIZE_V1 - 4;
        EXPECT(vp4d_plan_run(w, &old, &q), VP4D_STATUS_INVALID_ARGUMENT);
    }
    vp4d_plan_free(p);
    vp4d_plan_free(NULL);
    vp4d_world_free(w);
}

/* A glTF scene loads through the same call as a scenario file (the
 * street example: 2 walkers, 2 cameras, 328 set triangles, 21 steps); a
 * truncated copy of it is a parse error naming the file. */
static void test_scene_file(const char *path) {
    vp4d_world *w = NULL;
    vp4d_world_info_t info;
    char truncated[4096];
    FILE *in, *out;
    unsigned char head[200];
    size_t n;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.actors == 2 && info.drones == 2 && info.steps == 21 && info.set_triangles == 328);
    vp4d_world_free(w);
    w = (vp4d_world *)0x1;
    snprintf(truncated, sizeof truncated, "%s.truncated.glb", path);
    in = fopen(path, "rb");
    CHECK(in != NULL);
    if (in == NULL) return;
    n = fread(head, 1, sizeof head, in);
    fclose(in);
    out = fopen(truncated, "wb");
    CHECK(out != NULL);
    if (out == NULL) return;
    fwrite(head, 1, n, out);
    fclose(out);
    EXPECT(vp4d_world_load(truncated, &w), VP4D_STATUS_PARSE);
    CHECK(contains(vp4d_last_error_message(), "truncated.glb"));
    CHECK(w == (vp4d_world *)0x1);
    remove(truncated);
}

/* The replanner: a 24 x 16 flat map with an 8 m block, one actor walking
 * east along y = 3.5 with a deviation it observes (binary-exact offsets),
 * two drones. 50 ticks in one call each, the same 50 sliced one drone per
 * call in a second replanner: equal plans; every plan starts at the
 * drone's cell, moves at most one cell per step at constant altitude and
 * stays on the map. Then bad observations, a budget too small to plan,
 * and the copy-out's checks. */
#define RP_NX 24
#define RP_NY 16
#define RP_STEPS 50
#define RP_H 5
static void test_replanner(void) {
    static const double dev[8] = {0.0, 0.25, 0.5, 0.25, 0.0, -0.25, -0.5, -0.25};
    double heights[RP_NX * RP_NY];
    vp4d_pose2 script[RP_STEPS];
    vp4d_world_builder *b = NULL;
    vp4d_world *w = NULL;
    vp4d_actor_desc actor;
    vp4d_drone_desc drone;
    vp4d_replanner_desc desc;
    vp4d_replanner *one = NULL, *sliced = NULL;
    vp4d_replanner_info_t info;
    vp4d_pose drones[2], poses[RP_H], other[RP_H], nan_drones[2];
    vp4d_pose2 seen, bad_actor;
    size_t len = 0;
    uint32_t done = 7;
    int i, j, k, d, calls;
    for (i = 0; i < RP_NX * RP_NY; i++) heights[i] = 0.0;
    for (i = 10; i < 14; i++)
        for (j = 6; j < 10; j++) heights[i * RP_NY + j] = 8.0;
    for (k = 0; k < RP_STEPS; k++) {
        script[k].x = 2.0 + 0.375 * k;
        script[k].y = 3.5;
        script[k].yaw = 0.0;
    }
    EXPECT(vp4d_world_builder_new(heights, RP_NX, RP_NY, 1.0, 0.0, 0.0, RP_STEPS, 0.5, &b), VP4D_STATUS_OK);
    memset(&actor, 0, sizeof actor);
    actor.struct_size = sizeof actor;
    actor.shape = VP4D_SHAPE_BOX;
    actor.length = 0.5;
    actor.width = 0.6;
    actor.height = 1.8;
    actor.safety_radius = 0.5;
    EXPECT(vp4d_world_builder_add_actor(b, &actor, script, RP_STEPS), VP4D_STATUS_OK);
    memset(&drone, 0, sizeof drone);
    drone.struct_size = sizeof drone;
    drone.width = 400;
    drone.height = 300;
    drone.focal_px = 250.0;
    drone.tilt = 1.2;
    drone.start.z = 5.0;
    drone.max_speed = 2.0;
    drone.max_yaw_rate = 0.8;
    drone.safety_radius = 0.5;
    drone.start.x = 2.5;
    drone.start.y = 12.5;
    drone.start.yaw = -1.0;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    drone.start.x = 6.5;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_OK);
    vp4d_world_builder_free(b);

    EXPECT(vp4d_replanner_desc_init(NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_replanner_desc_init(&desc), VP4D_STATUS_OK);
    CHECK(desc.struct_size == sizeof desc && desc.horizon == 10 && desc.planner == VP4D_PLANNER_VIEW_SEARCH);
    CHECK(desc.budget_ms == 100.0);
    desc.planner = 99;
    EXPECT(vp4d_replanner_new(w, &desc, &one), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.planner = 99"));
    desc.planner = VP4D_PLANNER_VIEW_SEARCH;
    desc.horizon = 1;
    EXPECT(vp4d_replanner_new(w, &desc, &one), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "horizon"));
    desc.horizon = RP_H;
    desc.budget_ms = -1.0;
    EXPECT(vp4d_replanner_new(w, &desc, &one), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.budget_ms = -1"));
    desc.budget_ms = 0.0; /* no limit: the two replanners must agree exactly */
    desc.struct_size = 4;
    EXPECT(vp4d_replanner_new(w, &desc, &one), VP4D_STATUS_INVALID_ARGUMENT);
    desc.struct_size = sizeof desc;
    EXPECT(vp4d_replanner_new(NULL, &desc, &one), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_replanner_new(w, &desc, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_replanner_new(w, &desc, &one), VP4D_STATUS_OK);
    EXPECT(vp4d_replanner_new(w, &desc, &sliced), VP4D_STATUS_OK);
    vp4d_world_free(w); /* the replanners keep their own copy */

    info.struct_size = sizeof info;
    EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.has_plan == 0 && info.in_progress == 0 && info.drones == 2 && info.horizon == RP_H);
    EXPECT(vp4d_replanner_plan(one, 0, poses, RP_H, &len), VP4D_STATUS_INVALID_ARGUMENT);
    EXPECT(vp4d_replanner_step(one, 1, &done), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "observe first"));
    EXPECT(vp4d_replanner_tick(one, 0.0), VP4D_STATUS_INVALID_ARGUMENT);

    for (d = 0; d < 2; d++) {
        drones[d].x = d == 0 ? 2.5 : 6.5;
        drones[d].y = 12.5;
        drones[d].z = 5.0;
        drones[d].yaw = -1.0;
    }
    for (k = 0; k < RP_STEPS; k++) {
        double time = 0.5 * k;
        seen.x = script[k].x + dev[k % 8];
        seen.y = 3.5 + dev[(k + 3) % 8];
        seen.yaw = 0.0;
        EXPECT(vp4d_replanner_observe(one, time, drones, 2, &seen, 1), VP4D_STATUS_OK);
        EXPECT(vp4d_replanner_tick(one, 0.0), VP4D_STATUS_OK);
        EXPECT(vp4d_replanner_observe(sliced, time, drones, 2, &seen, 1), VP4D_STATUS_OK);
        calls = 0;
        for (;;) {
            vp4d_status st = vp4d_replanner_step(sliced, 1, &done);
            calls++;
            if (st != VP4D_STATUS_IN_PROGRESS) {
                EXPECT(st, VP4D_STATUS_OK);
                break;
            }
            CHECK(done == 0 && vp4d_last_error_message()[0] == '\0');
            if (calls > 10) break;
        }
        CHECK(calls == 2 && done == 1); /* one drone per call */
        EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_OK);
        CHECK(info.has_plan == 1 && info.in_progress == 0 && info.time == time && info.step_seconds == 0.5);
        CHECK(info.budget_exhausted == 0 && info.myopic_drones == 0);
        for (d = 0; d < 2; d++) {
            EXPECT(vp4d_replanner_plan(one, (uint32_t)d, poses, RP_H, &len), VP4D_STATUS_OK);
            CHECK(len == RP_H);
            EXPECT(vp4d_replanner_plan(sliced, (uint32_t)d, other, RP_H, &len), VP4D_STATUS_OK);
            CHECK(memcmp(poses, other, sizeof poses) == 0);
            /* Step 0 is the cell the drone is in; then one-cell moves. */
            CHECK(fabs(poses[0].x - drones[d].x) <= 0.5 && fabs(poses[0].y - drones[d].y) <= 0.5);
            for (i = 0; i < RP_H; i++) {
                CHECK(poses[i].z == 5.0 && poses[i].x > 0.0 && poses[i].x < RP_NX && poses[i].y > 0.0 &&
                      poses[i].y < RP_NY);
                if (i > 0) CHECK(hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y) < 1.5);
            }
            drones[d] = poses[1]; /* fly the next pose */
        }
    }

    /* Bad observations name the field and leave the replanner usable. */
    EXPECT(vp4d_replanner_observe(one, 1.0, drones, 2, &seen, 1), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "after the last observation"));
    memcpy(nan_drones, drones, sizeof drones);
    nan_drones[1].x = NAN;
    EXPECT(vp4d_replanner_observe(one, 100.0, nan_drones, 2, &seen, 1), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "drones[1].start[0] = NaN"));
    EXPECT(vp4d_replanner_observe(one, 100.0, drones, 1, &seen, 1), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "drones = 1 poses"));
    EXPECT(vp4d_replanner_observe(one, 100.0, drones, 2, &seen, 2), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "actor_count = 2"));
    bad_actor = seen;
    bad_actor.x = 1e9;
    EXPECT(vp4d_replanner_observe(one, 100.0, drones, 2, &bad_actor, 1), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "outside the map"));
    EXPECT(vp4d_replanner_observe(one, 100.0, NULL, 2, &seen, 1), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_replanner_observe(NULL, 100.0, drones, 2, &seen, 1), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.has_plan == 1 && info.in_progress == 0 && info.time == 0.5 * (RP_STEPS - 1));
    EXPECT(vp4d_replanner_tick(one, -1.0), VP4D_STATUS_INVALID_ARGUMENT);
    /* A budget far too small: the drones fly their fallbacks, still a plan. */
    seen.x += 0.375;
    EXPECT(vp4d_replanner_observe(one, 0.5 * RP_STEPS, drones, 2, &seen, 1), VP4D_STATUS_OK);
    EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.in_progress == 1);
    EXPECT(vp4d_replanner_tick(one, 1e-6), VP4D_STATUS_OK);
    EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.budget_exhausted == 1 && info.shifted_drones + info.myopic_drones == 2);
    EXPECT(vp4d_replanner_plan(one, 0, poses, RP_H, &len), VP4D_STATUS_OK);
    CHECK(fabs(poses[0].x - drones[0].x) <= 0.5 && fabs(poses[0].y - drones[0].y) <= 0.5);
    /* Copy-out checks. */
    EXPECT(vp4d_replanner_plan(one, 9, poses, RP_H, &len), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_replanner_plan(one, 0, poses, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == RP_H);
    EXPECT(vp4d_replanner_plan(one, 0, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    EXPECT(vp4d_replanner_plan(one, 0, poses, RP_H, NULL), VP4D_STATUS_NULL_ARGUMENT);
    info.struct_size = 0;
    EXPECT(vp4d_replanner_info(one, &info), VP4D_STATUS_INVALID_ARGUMENT);
    EXPECT(vp4d_replanner_step(one, 1, NULL), VP4D_STATUS_NULL_ARGUMENT);
    vp4d_replanner_free(one);
    vp4d_replanner_free(sliced);
    vp4d_replanner_free(NULL);
}

int main(int argc, char **argv) {
    FILE *out;
    if (argc != 3) {
        fprintf(stderr, "usage: %s SCENARIO.yaml OUT.txt\n", argv[0]);
        return 2;
    }
    out = fopen(argv[2], "w");
    if (out == NULL) {
        perror(argv[2]);
        return 2;
    }
    test_versions_and_errors();
    test_world_loading(argv[1]);
    test_builder();
    test_meshes();
    if (getenv("VP4D_HARNESS_SCENE") != NULL) test_scene_file(getenv("VP4D_HARNESS_SCENE"));
    test_coverage(argv[1]);
    test_plan(argv[1], out);
    test_replanner();
    fclose(out);
    if (failures > 0) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all C ABI checks passed\n");
    return 0;
}
