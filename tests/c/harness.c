/* The C harness of vp4d's ABI: the entry points and their negative cases
 * (image clustering is tests/c/cluster.c's, the export and start
 * configurations are tests/export_abi.rs's and tests/csharp.rs's), struct
 * layouts, 8 threads on one world. Built by tests/c_abi.rs with
 * cc -std=c99 -Wall -Wextra -Wpedantic -Werror, linked statically and
 * dynamically. Usage: harness SCENARIO.yaml OUT.txt
 * OUT.txt receives the plan (trajectories and rewards) and its smoothing
 * (samples and knot times) for the Rust side to compare with its own plan
 * and smoothing of the same scenario.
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

/* The _desc_init functions fill a struct like any output: up to the
 * struct_size the caller sets first. */
#define INIT(fn, d) ((d)->struct_size = (uint32_t)sizeof *(d), fn(d))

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
STATIC_ASSERT(sizeof(vp4d_world_info) == 48, world_info_size);
STATIC_ASSERT(offsetof(vp4d_world_info, cell_size) == 32, world_info_cell_size);
STATIC_ASSERT(sizeof(vp4d_coverage_desc) == 24, coverage_desc_size);
STATIC_ASSERT(offsetof(vp4d_coverage_desc, render_scale) == 16, coverage_desc_scale);
STATIC_ASSERT(sizeof(vp4d_plan_summary) == 56, plan_summary_size);
STATIC_ASSERT(offsetof(vp4d_plan_summary, conflict_events) == VP4D_PLAN_SUMMARY_SIZE_V1, plan_summary_v1);
STATIC_ASSERT(offsetof(vp4d_plan_summary, mean_view_reward) == 16, plan_summary_mean);
STATIC_ASSERT(sizeof(vp4d_actor_desc) == 80, actor_desc_size);
STATIC_ASSERT(offsetof(vp4d_actor_desc, length) == 16, actor_desc_length);
STATIC_ASSERT(offsetof(vp4d_actor_desc, poses) == 56, actor_desc_poses);
STATIC_ASSERT(offsetof(vp4d_actor_desc, name) == 72, actor_desc_name);
STATIC_ASSERT(sizeof(vp4d_camera) == 32, camera_size);
STATIC_ASSERT(offsetof(vp4d_camera, focal_px) == 8, camera_focal);
STATIC_ASSERT(sizeof(vp4d_drone_desc) == 120, drone_desc_size);
STATIC_ASSERT(offsetof(vp4d_drone_desc, max_yaw_acceleration) == VP4D_DRONE_DESC_SIZE_V1, drone_desc_yaw_acceleration);
STATIC_ASSERT(offsetof(vp4d_drone_desc, start) == 8, drone_desc_start);
STATIC_ASSERT(offsetof(vp4d_drone_desc, camera) == 40, drone_desc_camera);
STATIC_ASSERT(offsetof(vp4d_drone_desc, max_acceleration) == 96, drone_desc_acceleration);
STATIC_ASSERT(sizeof(vp4d_world_builder_desc) == 56, world_builder_desc_size);
STATIC_ASSERT(offsetof(vp4d_world_builder_desc, heights) == 16, world_builder_desc_heights);
STATIC_ASSERT(offsetof(vp4d_world_builder_desc, step_seconds) == 48, world_builder_desc_step);
STATIC_ASSERT(offsetof(vp4d_plan_desc, stationary_bonus) == 24, plan_desc_bonus);
STATIC_ASSERT(offsetof(vp4d_plan_desc, progress) == 40, plan_desc_progress);
STATIC_ASSERT(sizeof(vp4d_plan_desc) == 80, plan_desc_size);
STATIC_ASSERT(offsetof(vp4d_plan_desc, time_budget_seconds) == VP4D_PLAN_DESC_SIZE_V1, plan_desc_v1);
STATIC_ASSERT(sizeof(vp4d_trajectory_desc) == 80, trajectory_desc_size);
STATIC_ASSERT(offsetof(vp4d_trajectory_desc, camera) == 16, trajectory_desc_camera);
STATIC_ASSERT(offsetof(vp4d_trajectory_desc, poses) == 56, trajectory_desc_poses);
STATIC_ASSERT(offsetof(vp4d_world_info, set_triangles) == 28, world_info_set_triangles);
STATIC_ASSERT(sizeof(vp4d_mesh_actor_desc) == 112 && offsetof(vp4d_mesh_actor_desc, frames) == VP4D_MESH_ACTOR_DESC_SIZE_V1, mesh_actor_desc_size);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, vertices) == 8, mesh_actor_desc_vertices);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, steps) == 64, mesh_actor_desc_steps);
STATIC_ASSERT(offsetof(vp4d_mesh_actor_desc, name) == 80, mesh_actor_desc_name);
STATIC_ASSERT(sizeof(vp4d_replanner_desc) == 64, replanner_desc_size);
STATIC_ASSERT(offsetof(vp4d_replanner_desc, keep_out_sigmas) == VP4D_REPLANNER_DESC_SIZE_V1, replanner_desc_v1);
STATIC_ASSERT(sizeof(vp4d_command) == 104 && offsetof(vp4d_command, yaw_rate) == 96, command_layout);
STATIC_ASSERT(offsetof(vp4d_replanner_desc, budget_ms) == 24, replanner_desc_budget);
STATIC_ASSERT(sizeof(vp4d_replanner_info) == 80, replanner_info_size);
STATIC_ASSERT(offsetof(vp4d_replanner_info, time) == 32, replanner_info_time);
STATIC_ASSERT(offsetof(vp4d_replanner_info, views_rendered) == 56, replanner_info_views);
STATIC_ASSERT(offsetof(vp4d_replanner_info, view_reward) == 72, replanner_info_reward);
STATIC_ASSERT(sizeof(vp4d_simulate_desc) == 64, simulate_desc_size);
STATIC_ASSERT(offsetof(vp4d_simulate_desc, seed) == 24, simulate_desc_seed);
STATIC_ASSERT(offsetof(vp4d_simulate_desc, keep_out_cap) == 56, simulate_desc_keep_out_cap);
STATIC_ASSERT(sizeof(vp4d_simulation_info) == 144, simulation_info_size);
STATIC_ASSERT(offsetof(vp4d_simulation_info, seed) == 64, simulation_info_seed);
STATIC_ASSERT(offsetof(vp4d_simulation_info, realized_mean_view_reward) == 80, simulation_info_reward);
STATIC_ASSERT(offsetof(vp4d_simulation_info, views_rendered) == 128, simulation_info_views);
STATIC_ASSERT(offsetof(vp4d_simulation_info, wall_seconds) == 136, simulation_info_wall);
STATIC_ASSERT(sizeof(vp4d_smooth_desc) == 56, smooth_desc_size);
STATIC_ASSERT(offsetof(vp4d_smooth_desc, max_speed) == 16, smooth_desc_max_speed);
STATIC_ASSERT(offsetof(vp4d_smooth_desc, sample_rate) == 48, smooth_desc_sample_rate);
STATIC_ASSERT(sizeof(vp4d_smooth_info) == 72, smooth_info_size);
STATIC_ASSERT(offsetof(vp4d_smooth_info, violations) == 24, smooth_info_violations);
STATIC_ASSERT(offsetof(vp4d_smooth_info, duration) == 32, smooth_info_duration);
STATIC_ASSERT(offsetof(vp4d_smooth_info, sample_rate) == 64, smooth_info_sample_rate);
STATIC_ASSERT(sizeof(vp4d_sample) == 104, sample_size);
STATIC_ASSERT(offsetof(vp4d_sample, vx) == 48, sample_vx);
STATIC_ASSERT(offsetof(vp4d_sample, yaw_rate) == 96, sample_yaw_rate);
STATIC_ASSERT(sizeof(vp4d_violation) == 64, violation_size);
STATIC_ASSERT(offsetof(vp4d_violation, time) == 16, violation_time);
STATIC_ASSERT(offsetof(vp4d_violation, z) == 56, violation_z);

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

/* A builder on an `nx * ny` map of 1 m cells from the origin (ABI 2 takes a
 * vp4d_world_builder_desc; the tests build many worlds this way). */
static vp4d_status new_builder(const double *heights, uint32_t nx, uint32_t ny, double cell_size, uint32_t steps,
                               double step_seconds, vp4d_world_builder **out) {
    vp4d_world_builder_desc d;
    vp4d_status s = INIT(vp4d_world_builder_desc_init, &d);
    if (s != VP4D_STATUS_OK) return s;
    d.heights = heights;
    d.map_nx = nx;
    d.map_ny = ny;
    d.cell_size = cell_size;
    d.steps = steps;
    d.step_seconds = step_seconds;
    return vp4d_world_builder_new(&d, out);
}

static void test_versions_and_errors(void) {
    char small[4];
    char buf[256];
    size_t len = 0;
    CHECK(vp4d_abi_version() == VP4D_ABI_VERSION);
    CHECK(strcmp(vp4d_version_string(), "0.5.0") == 0);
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
    vp4d_world_info info;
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
    EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_INVALID_ARGUMENT); /* struct_size not set */
    CHECK(contains(vp4d_last_error_message(), "info.struct_size = 0") &&
          contains(vp4d_last_error_message(), "sizeof(vp4d_world_info)"));
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.actors == 2 && info.faces == 24 && info.drones == 4 && info.steps == 15);
    CHECK(info.map_nx == 30 && info.map_ny == 30 && info.cell_size == 1.0);
    EXPECT(vp4d_world_get_info(NULL, &info), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_world_get_info(w, NULL), VP4D_STATUS_NULL_ARGUMENT);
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
    vp4d_world_info info;
    int i;
    for (i = 0; i < 36; i++) heights[i] = 0.0;
    heights[3 * 6 + 2] = 6.0; /* cell (x = 3, y = 2): x-major */
    EXPECT(vp4d_world_builder_new(NULL, &b), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(new_builder(heights, 0, 6, 1.0, 3, 1.0, &b), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.map_nx = 0"));
    EXPECT(new_builder(heights, 6, 6, -1.0, 3, 1.0, &b), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "height_map.cell_size"));
    EXPECT(new_builder(heights, 6, 6, 1.0, 3, 1.0, &b), VP4D_STATUS_OK);
    memset(&actor, 0, sizeof actor);
    actor.struct_size = sizeof actor;
    actor.shape = VP4D_SHAPE_CYLINDER;
    actor.sides = 8;
    actor.radius = 0.35;
    actor.height = 1.8;
    actor.poses = NULL;
    actor.steps = 3;
    EXPECT(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_NULL_ARGUMENT);
    actor.poses = traj;
    actor.steps = 3;
    EXPECT(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_OK);
    EXPECT(INIT(vp4d_drone_desc_init, &drone), VP4D_STATUS_OK);
    drone.safety_radius = 0.0;
    drone.camera.width = 640;
    drone.camera.height = 480;
    drone.camera.focal_px = 500.0;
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
    EXPECT(new_builder(heights, 6, 6, 1.0, 3, 1.0, &b), VP4D_STATUS_OK);
    actor.poses = traj;
    actor.steps = 3;
    EXPECT(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_OK);
    drone.start.x = 4.5;
    drone.start.y = 4.5;
    drone.start.yaw = -2.3;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_OK);
    vp4d_world_builder_free(b);
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.actors == 1 && info.faces == 10 && info.drones == 1 && info.steps == 3);
    /* The drone comes back as it went in, with its principal point made explicit. */
    {
        vp4d_drone_desc got;
        memset(&got, 0xab, sizeof got);
        got.struct_size = sizeof got;
        EXPECT(vp4d_world_get_drone(w, 0, &got), VP4D_STATUS_OK);
        CHECK(got.struct_size == sizeof got && got.camera.width == 640 && got.camera.height == 480);
        CHECK(got.camera.focal_px == 500.0 && got.camera.cx == 320.0 && got.camera.cy == 240.0 && got.tilt == 1.2);
        CHECK(got.max_acceleration == 3.0 && got.max_yaw_acceleration == 2.0);
        CHECK(got.start.x == 4.5 && got.start.y == 4.5 && got.start.z == 5.0 && got.start.yaw == -2.3);
        CHECK(got.max_speed == 1.0 && got.max_yaw_rate == 1.0 && got.safety_radius == 0.0);
        EXPECT(vp4d_world_get_drone(w, 1, &got), VP4D_STATUS_OUT_OF_RANGE);
        CHECK(contains(vp4d_last_error_message(), "drone = 1: the world has 1 drones"));
        EXPECT(vp4d_world_get_drone(w, 0, NULL), VP4D_STATUS_NULL_ARGUMENT);
        EXPECT(vp4d_world_get_drone(NULL, 0, &got), VP4D_STATUS_NULL_ARGUMENT);
        got.struct_size = 8;
        EXPECT(vp4d_world_get_drone(w, 0, &got), VP4D_STATUS_INVALID_ARGUMENT);
        CHECK(contains(vp4d_last_error_message(), "struct_size"));
    }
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
    vp4d_world_info info;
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
    EXPECT(new_builder(heights, 12, 3, 1.0, 12, 1.0, &b), VP4D_STATUS_OK);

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
    EXPECT(INIT(vp4d_mesh_actor_desc_init, &actor), VP4D_STATUS_OK);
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

    EXPECT(INIT(vp4d_drone_desc_init, &drone), VP4D_STATUS_OK);
    drone.safety_radius = 0.0;
    drone.camera.width = 640;
    drone.camera.height = 480;
    drone.camera.focal_px = 500.0;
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
    EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_OK);
    CHECK(info.set_triangles == 12 && info.actors == 1 && info.faces == 5 && info.steps == 12);
    EXPECT(vp4d_plan_run(w, NULL, &p), VP4D_STATUS_OK);
    EXPECT(vp4d_plan_get_trajectory(p, 0, poses, 12, &len), VP4D_STATUS_OK);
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
    EXPECT(INIT(vp4d_coverage_desc_init, &desc), VP4D_STATUS_OK);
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
            EXPECT(vp4d_coverage_get_backend_name(e, name, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
            CHECK(len > 5);
            EXPECT(vp4d_coverage_get_backend_name(e, name, sizeof name, &len), VP4D_STATUS_OK);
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
        EXPECT(vp4d_coverage_get_backend_name(NULL, name, sizeof name, &len), VP4D_STATUS_NULL_ARGUMENT);
    }
    desc.backend = 99;
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.backend = 99"));
    desc.backend = VP4D_BACKEND_CPU;
    desc.render_scale = 3.0;
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "render_scale"));
    desc.render_scale = 0.0;
    /* The memory budget: under 1 MiB is refused; under 1 MiB the engine's
       frames (400 x 300 render pixels, 12 bytes each, per worker) do not
       fit, and the engine is refused before it allocates them. */
    EXPECT(vp4d_set_memory_budget(12), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "memory_budget = 12"));
    EXPECT(vp4d_set_memory_budget((uint64_t)1 << 20), VP4D_STATUS_OK);
    CHECK(vp4d_get_memory_budget() == ((uint64_t)1 << 20));
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_TOO_LARGE);
    CHECK(contains(vp4d_last_error_message(), "render_scale = 0.1") &&
          contains(vp4d_last_error_message(), "over the memory budget of 1.0 MiB"));
    CHECK(e == NULL);
    EXPECT(vp4d_set_memory_budget(0), VP4D_STATUS_OK);
    CHECK(vp4d_get_memory_budget() == ((uint64_t)4 << 30));
    EXPECT(vp4d_coverage_new(NULL, &desc, &e), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_coverage_new(w, &desc, &e), VP4D_STATUS_OK);
    {
        char name[8];
        EXPECT(vp4d_coverage_get_backend_name(e, name, sizeof name, &len), VP4D_STATUS_OK);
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
    vp4d_plan_summary summary;
    vp4d_pose poses[64];
    vp4d_pose all[4 * 15];
    double rewards[64], mount_pitch[64];
    size_t len = 0, json_len = 0, k;
    char tiny[8];
    char *json;
    int cancelled = 0;
    uint32_t d;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    EXPECT(INIT(vp4d_plan_desc_init, &desc), VP4D_STATUS_OK);
    desc.progress = cancel_progress;
    desc.user = &cancelled;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_CANCELLED);
    CHECK(cancelled == 1 && p == NULL);
    desc.progress = count_progress;
    desc.user = NULL;
    desc.planner = 42;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_INVALID_ARGUMENT);
    /* A motion model over the file's (a corpus file's is one_cell): the
     * dynamic lattice, whose plan the Rust API must give too. */
    desc.planner = VP4D_PLANNER_VIEW_SEARCH;
    desc.backend = VP4D_BACKEND_CPU;
    desc.motion = 9;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.motion = 9") && p == NULL);
    desc.motion = VP4D_MOTION_DYNAMIC;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_OK);
    summary.struct_size = sizeof summary;
    EXPECT(vp4d_plan_get_summary(p, &summary), VP4D_STATUS_OK);
    printf("motion %u %.17g\n", summary.steps, summary.mean_view_reward);
    vp4d_plan_free(p);
    p = NULL;
    desc.motion = VP4D_MOTION_FROM_FILE;
    desc.backend = VP4D_BACKEND_AUTO;
    /* The coordinated planner with the view search: no breaches. */
    desc.planner = VP4D_PLANNER_COORDINATED_SEARCH;
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_OK);
    summary.struct_size = 0;
    EXPECT(vp4d_plan_get_summary(p, &summary), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "summary.struct_size = 0"));
    EXPECT(vp4d_plan_get_summary(p, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "summary is NULL") == 0);
    summary.struct_size = sizeof summary;
    EXPECT(vp4d_plan_get_summary(p, &summary), VP4D_STATUS_OK);
    CHECK(summary.drones == 4 && summary.collisions == 0 && summary.mean_view_reward > 0.0);
    vp4d_plan_free(p);
    p = NULL;
    desc.planner = VP4D_PLANNER_SEQUENTIAL;
    desc.threads = 2;
    EXPECT(vp4d_plan_run(NULL, &desc, &p), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_plan_run(w, &desc, &p), VP4D_STATUS_OK);
    CHECK(progress_calls > 0);
    summary.struct_size = sizeof summary;
    EXPECT(vp4d_plan_get_summary(p, &summary), VP4D_STATUS_OK);
    CHECK(summary.drones == 4 && summary.steps == 15 && summary.collisions == 0);
    CHECK(summary.mean_view_reward > 0.0 && fabs(summary.mean_view_reward_per_drone * 4 - summary.mean_view_reward) < 1e-9);
    EXPECT(vp4d_plan_get_view_rewards(p, rewards, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == 15);
    EXPECT(vp4d_plan_get_view_rewards(p, rewards, 64, &len), VP4D_STATUS_OK);
    for (k = 0; k < len; k++) fprintf(out, "reward %zu %.17g\n", k, rewards[k]);
    for (d = 0; d < summary.drones; d++) {
        EXPECT(vp4d_plan_get_trajectory(p, d, poses, 64, &len), VP4D_STATUS_OK);
        CHECK(len == 15);
        for (k = 0; k < len; k++) {
            fprintf(out, "pose %u %zu %.17g %.17g %.17g %.17g\n", d, k, poses[k].x, poses[k].y, poses[k].z, poses[k].yaw);
            all[d * 15 + k] = poses[k];
        }
    }
    EXPECT(vp4d_plan_get_trajectory(p, 4, poses, 64, &len), VP4D_STATUS_OUT_OF_RANGE);
    /* Planned trajectories film at each drone's mount: pitch = pi/2 - tilt. */
    for (d = 0; d < summary.drones; d++) {
        vp4d_drone_desc drone;
        drone.struct_size = sizeof drone;
        EXPECT(vp4d_world_get_drone(w, d, &drone), VP4D_STATUS_OK);
        EXPECT(vp4d_plan_get_trajectory_pitch(p, d, mount_pitch, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
        CHECK(len == 15);
        EXPECT(vp4d_plan_get_trajectory_pitch(p, d, mount_pitch, 64, &len), VP4D_STATUS_OK);
        for (k = 0; k < len; k++) CHECK(mount_pitch[k] == 1.5707963267948966 - drone.tilt);
    }
    EXPECT(vp4d_plan_get_trajectory_pitch(p, 4, mount_pitch, 64, &len), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(contains(vp4d_last_error_message(), "drone = 4"));
    len = 0;
    EXPECT(vp4d_plan_get_trajectory_pitch(p, 0, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL); /* a length query */
    CHECK(len == 15);
    EXPECT(vp4d_plan_get_trajectory_pitch(NULL, 0, mount_pitch, 64, &len), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_plan_to_json(p, tiny, sizeof tiny, &json_len), VP4D_STATUS_BUFFER_TOO_SMALL);
    json = (char *)malloc(json_len);
    CHECK(json != NULL);
    EXPECT(vp4d_plan_to_json(p, json, json_len, &json_len), VP4D_STATUS_OK);
    CHECK(contains(json, "\"mean_view_reward_per_drone\"") && contains(json, "vp4d-plan/1"));
    free(json);
    /* Evaluating the plan's own trajectories reproduces its score. */
    {
        vp4d_plan_summary again;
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
        vp4d_world_info info;
        vp4d_plan_summary mine;
        double mine_rewards[15], pitch[4][15];
        info.struct_size = sizeof info;
        EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_OK);
        for (d = 0; d < 4; d++) {
            EXPECT(INIT(vp4d_trajectory_desc_init, &tr[d]), VP4D_STATUS_OK);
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
        tr[0].camera.focal_px = 625.0;
        tr[0].camera.width = 4000;
        tr[0].camera.height = 3000;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_OK);
        tr[0].camera.focal_px = NAN;
        EXPECT(vp4d_evaluate_trajectories(w, tr, 4, NULL, 0, &mine), VP4D_STATUS_INVALID_ARGUMENT);
        tr[0].camera.width = 0;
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
        vp4d_plan_summary qs;
        vp4d_plan_desc old;
        EXPECT(INIT(vp4d_plan_desc_init, &desc), VP4D_STATUS_OK);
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
        EXPECT(vp4d_plan_get_summary(q, &qs), VP4D_STATUS_OK);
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
    vp4d_world_info info;
    char truncated[4096];
    FILE *in, *out;
    unsigned char head[200];
    size_t n;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    EXPECT(vp4d_world_get_info(w, &info), VP4D_STATUS_OK);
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
    vp4d_replanner_info info;
    vp4d_command cmd;
    vp4d_vec2 vel[2];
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
    EXPECT(new_builder(heights, RP_NX, RP_NY, 1.0, RP_STEPS, 0.5, &b), VP4D_STATUS_OK);
    memset(&actor, 0, sizeof actor);
    actor.struct_size = sizeof actor;
    actor.shape = VP4D_SHAPE_BOX;
    actor.length = 0.5;
    actor.width = 0.6;
    actor.height = 1.8;
    actor.safety_radius = 0.5;
    actor.poses = script;
    actor.steps = RP_STEPS;
    EXPECT(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_OK);
    EXPECT(INIT(vp4d_drone_desc_init, &drone), VP4D_STATUS_OK);
    drone.safety_radius = 0.0;
    drone.camera.width = 400;
    drone.camera.height = 300;
    drone.camera.focal_px = 250.0;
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
    EXPECT(INIT(vp4d_replanner_desc_init, &desc), VP4D_STATUS_OK);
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
    EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.has_plan == 0 && info.in_progress == 0 && info.drones == 2 && info.horizon == RP_H);
    EXPECT(vp4d_replanner_get_plan(one, 0, poses, RP_H, &len), VP4D_STATUS_INVALID_ARGUMENT);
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
        /* One drone per call; when the second drone is boxed in by the
         * first, it is promoted and the tick starts over (two calls more). */
        CHECK(calls >= 2 && calls % 2 == 0 && done == 1);
        EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_OK);
        CHECK(info.has_plan == 1 && info.in_progress == 0 && info.time == time && info.step_seconds == 0.5);
        CHECK(info.budget_exhausted == 0 && info.myopic_drones == 0);
        for (d = 0; d < 2; d++) {
            EXPECT(vp4d_replanner_get_plan(one, (uint32_t)d, poses, RP_H, &len), VP4D_STATUS_OK);
            CHECK(len == RP_H);
            EXPECT(vp4d_replanner_get_plan(sliced, (uint32_t)d, other, RP_H, &len), VP4D_STATUS_OK);
            CHECK(memcmp(poses, other, sizeof poses) == 0);
            /* Step 0 is the cell the drone is in; then one-cell moves. */
            CHECK(fabs(poses[0].x - drones[d].x) <= 0.5 && fabs(poses[0].y - drones[d].y) <= 0.5);
            for (i = 0; i < RP_H; i++) {
                CHECK(poses[i].z == 5.0 && poses[i].x > 0.0 && poses[i].x < RP_NX && poses[i].y > 0.0 &&
                      poses[i].y < RP_NY);
                if (i > 0) CHECK(hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y) < 1.5);
            }
            /* The command follows the plan: at the tick its pose 0, one
             * step on its pose 1. */
            cmd.struct_size = sizeof cmd;
            EXPECT(vp4d_replanner_get_command(one, (uint32_t)d, 0.0, &cmd), VP4D_STATUS_OK);
            CHECK(cmd.drone == (uint32_t)d && cmd.time == time && fabs(cmd.x - poses[0].x) < 1e-9 &&
                  fabs(cmd.y - poses[0].y) < 1e-9 && cmd.z == 5.0);
            EXPECT(vp4d_replanner_get_command(one, (uint32_t)d, 0.5, &cmd), VP4D_STATUS_OK);
            CHECK(fabs(cmd.x - poses[1].x) < 1e-9 && fabs(cmd.y - poses[1].y) < 1e-9 && isfinite(cmd.vx) &&
                  isfinite(cmd.ax) && isfinite(cmd.yaw_rate));
            drones[d] = poses[1]; /* fly the next pose */
        }
    }
    cmd.struct_size = sizeof cmd;
    EXPECT(vp4d_replanner_get_command(one, 0, -1.0, &cmd), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(contains(vp4d_last_error_message(), "tau = -1"));
    EXPECT(vp4d_replanner_get_command(one, 9, 0.0, &cmd), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_replanner_get_command(one, 0, 0.0, NULL), VP4D_STATUS_NULL_ARGUMENT);
    vel[0].x = vel[0].y = vel[1].x = vel[1].y = 0.0;
    EXPECT(vp4d_replanner_observe_with_velocities(one, 100.0, drones, 2, vel, 1, &seen, 1),
           VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "velocity_count = 1"));
    vel[1].x = NAN;
    EXPECT(vp4d_replanner_observe_with_velocities(one, 100.0, drones, 2, vel, 2, &seen, 1),
           VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "velocities[1]"));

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
    EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.has_plan == 1 && info.in_progress == 0 && info.time == 0.5 * (RP_STEPS - 1));
    EXPECT(vp4d_replanner_tick(one, -1.0), VP4D_STATUS_INVALID_ARGUMENT);
    /* A budget far too small: the drones fly their fallbacks, still a plan. */
    seen.x += 0.375;
    EXPECT(vp4d_replanner_observe(one, 0.5 * RP_STEPS, drones, 2, &seen, 1), VP4D_STATUS_OK);
    EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.in_progress == 1);
    EXPECT(vp4d_replanner_tick(one, 1e-6), VP4D_STATUS_OK);
    EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_OK);
    CHECK(info.budget_exhausted == 1 && info.shifted_drones + info.myopic_drones == 2);
    EXPECT(vp4d_replanner_get_plan(one, 0, poses, RP_H, &len), VP4D_STATUS_OK);
    CHECK(fabs(poses[0].x - drones[0].x) <= 0.5 && fabs(poses[0].y - drones[0].y) <= 0.5);
    /* Copy-out checks. */
    EXPECT(vp4d_replanner_get_plan(one, 9, poses, RP_H, &len), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_replanner_get_plan(one, 0, poses, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == RP_H);
    EXPECT(vp4d_replanner_get_plan(one, 0, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    EXPECT(vp4d_replanner_get_plan(one, 0, poses, RP_H, NULL), VP4D_STATUS_NULL_ARGUMENT);
    info.struct_size = 0;
    EXPECT(vp4d_replanner_get_info(one, &info), VP4D_STATUS_INVALID_ARGUMENT);
    EXPECT(vp4d_replanner_step(one, 1, NULL), VP4D_STATUS_NULL_ARGUMENT);
    vp4d_replanner_free(one);
    vp4d_replanner_free(sliced);
    vp4d_replanner_free(NULL);
}

/* The smoothing (vp4d_plan_smooth) of the scenario's sequential plan (made
 * as test_plan makes it): the defaults, the length protocol and the
 * argument checks; the samples of a smoothing within explicit limits (and
 * its knot times) go to OUT for the Rust side to compare with its own. */
#define SM_DRONES 4
#define SM_STEPS 15
#define SM_MAX_SPEED 5.0
#define SM_MAX_ACCELERATION 4.0
#define SM_MAX_YAW_RATE 3.0

/* The samples of one trajectory: at i / rate from 0, the end (`duration`)
 * included, as many as vp4d documents; at rest at both ends; and their
 * finite differences within the limits: speed and yaw rate over every
 * interval, acceleration (second differences) where both intervals are the
 * sample spacing. */
static void check_samples(const vp4d_sample *s, size_t n, double duration, double rate, double vmax, double amax,
                          double wmax) {
    size_t i, whole = (size_t)floor(duration * rate);
    size_t expected = whole + 1 + (duration - (double)whole / rate > 1e-9 ? 1 : 0);
    CHECK(n == expected && n >= 3);
    if (n != expected || n < 3) return;
    CHECK(fabs(s[n - 1].t - duration) <= 1e-9);
    for (i = 0; i < n; i++) {
        const vp4d_sample *q = &s[i];
        if (i + 1 < n) CHECK(q->t == (double)i / rate);
        CHECK(isfinite(q->x) && isfinite(q->y) && isfinite(q->z) && isfinite(q->yaw) && isfinite(q->vx) &&
              isfinite(q->ax) && isfinite(q->yaw_rate));
        CHECK(q->pitch >= -1.5707963267948966 && q->pitch <= 1.5707963267948966);
        if (i + 1 < n) {
            const vp4d_sample *r = &s[i + 1];
            double dt = r->t - q->t;
            double speed = sqrt((r->x - q->x) * (r->x - q->x) + (r->y - q->y) * (r->y - q->y) +
                                (r->z - q->z) * (r->z - q->z)) /
                           dt;
            CHECK(dt > 0.0 && dt <= 1.0 / rate + 1e-12);
            CHECK(speed <= vmax * (1.0 + 1e-9));
            CHECK(fabs(r->yaw - q->yaw) / dt <= wmax * (1.0 + 1e-9));
        }
        if (i > 0 && i + 1 < n && fabs((s[i + 1].t - q->t) - (q->t - s[i - 1].t)) <= 1e-12) {
            double h = q->t - s[i - 1].t;
            double ax = s[i + 1].x - 2.0 * q->x + s[i - 1].x;
            double ay = s[i + 1].y - 2.0 * q->y + s[i - 1].y;
            double az = s[i + 1].z - 2.0 * q->z + s[i - 1].z;
            CHECK(sqrt(ax * ax + ay * ay + az * az) / (h * h) <= amax * (1.0 + 1e-9) + 1e-9);
        }
    }
    /* From rest to rest. */
    CHECK(s[0].vx == 0.0 && s[0].vy == 0.0 && s[0].vz == 0.0 && s[0].yaw_rate == 0.0);
    CHECK(s[0].ax == 0.0 && s[0].ay == 0.0 && s[0].az == 0.0);
    CHECK(s[n - 1].vx == 0.0 && s[n - 1].vy == 0.0 && s[n - 1].vz == 0.0 && s[n - 1].yaw_rate == 0.0);
}

/* The first sample is the plan's first pose, the last its last (the yaw
 * unwrapped, so equal modulo 2 pi). */
static void check_ends(const vp4d_sample *s, size_t n, const vp4d_pose *poses, size_t steps) {
    const vp4d_pose *a = &poses[0], *b = &poses[steps - 1];
    const vp4d_sample *e = &s[n - 1];
    CHECK(fabs(s[0].x - a->x) <= 1e-9 && fabs(s[0].y - a->y) <= 1e-9 && fabs(s[0].z - a->z) <= 1e-9);
    CHECK(fabs(s[0].yaw - a->yaw) <= 1e-9);
    CHECK(fabs(e->x - b->x) <= 1e-9 && fabs(e->y - b->y) <= 1e-9 && fabs(e->z - b->z) <= 1e-9);
    CHECK(fabs(remainder(e->yaw - b->yaw, 6.283185307179586)) <= 1e-9);
}

/* A copy of drone `drone`'s samples (malloc'd; the caller frees it) and
 * their count in *n; NULL on failure. */
static vp4d_sample *fetch_samples(const vp4d_smooth *s, uint32_t drone, size_t *n) {
    vp4d_sample *buf;
    size_t len = 0;
    *n = 0;
    if (vp4d_smooth_get_samples(s, drone, NULL, 0, &len) != VP4D_STATUS_BUFFER_TOO_SMALL || len == 0) return NULL;
    buf = (vp4d_sample *)malloc(len * sizeof *buf);
    if (buf == NULL) return NULL;
    if (vp4d_smooth_get_samples(s, drone, buf, len, n) != VP4D_STATUS_OK || *n != len) {
        free(buf);
        *n = 0;
        return NULL;
    }
    return buf;
}

/* Two smoothings with the same samples (bit for bit) for every drone. */
static int same_samples(const vp4d_smooth *a, const vp4d_smooth *b, uint32_t drones) {
    uint32_t d;
    int same = 1;
    for (d = 0; d < drones; d++) {
        size_t na = 0, nb = 0;
        vp4d_sample *sa = fetch_samples(a, d, &na), *sb = fetch_samples(b, d, &nb);
        if (sa == NULL || sb == NULL || na != nb || memcmp(sa, sb, na * sizeof *sa) != 0) same = 0;
        free(sa);
        free(sb);
    }
    return same;
}

static void expect_bad_smooth_desc(const vp4d_world *w, const vp4d_plan *p, const vp4d_smooth_desc *desc,
                                   const char *field) {
    vp4d_smooth *s = (vp4d_smooth *)0x1; /* must stay untouched */
    EXPECT(vp4d_plan_smooth(w, p, desc, &s), VP4D_STATUS_INVALID_ARGUMENT);
    if (!contains(vp4d_last_error_message(), field)) {
        fprintf(stderr, "the message should name %s\n", field);
        failures++;
    }
    CHECK(s == (vp4d_smooth *)0x1);
}

typedef struct {
    const vp4d_smooth *smooth;
    uint32_t drone;
    vp4d_sample *samples;
    size_t len;
} samples_job;

static void *run_samples(void *arg) {
    samples_job *job = (samples_job *)arg;
    job->samples = fetch_samples(job->smooth, job->drone, &job->len);
    return NULL;
}

static void test_smooth(const char *path, FILE *out) {
    vp4d_world *w = NULL;
    vp4d_plan *p = NULL;
    vp4d_plan_desc pdesc;
    vp4d_world_info winfo;
    vp4d_smooth_desc desc, bad;
    vp4d_smooth *s = NULL, *defaults = NULL, *again = NULL, *sentinel = (vp4d_smooth *)0x1;
    vp4d_smooth_info info, dinfo;
    vp4d_violation violation;
    vp4d_pose poses[SM_DRONES][SM_STEPS];
    vp4d_sample *samples[SM_DRONES];
    size_t counts[SM_DRONES];
    vp4d_sample few[2], few_before[2];
    double knots[SM_STEPS + 1], step, lag = 0.0;
    size_t len = 0, k;
    uint32_t d;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    winfo.struct_size = sizeof winfo;
    EXPECT(vp4d_world_get_info(w, &winfo), VP4D_STATUS_OK);
    CHECK(winfo.drones == SM_DRONES && winfo.steps == SM_STEPS);
    step = winfo.step_seconds;
    EXPECT(INIT(vp4d_plan_desc_init, &pdesc), VP4D_STATUS_OK);
    pdesc.planner = VP4D_PLANNER_SEQUENTIAL;
    pdesc.threads = 2;
    EXPECT(vp4d_plan_run(w, &pdesc, &p), VP4D_STATUS_OK);
    for (d = 0; d < SM_DRONES; d++) {
        EXPECT(vp4d_plan_get_trajectory(p, d, poses[d], SM_STEPS, &len), VP4D_STATUS_OK);
        CHECK(len == SM_STEPS);
    }

    /* The defaults. */
    EXPECT(vp4d_smooth_desc_init(NULL), VP4D_STATUS_NULL_ARGUMENT);
    memset(&desc, 0xab, sizeof desc); /* old contents are ignored */
    EXPECT(INIT(vp4d_smooth_desc_init, &desc), VP4D_STATUS_OK);
    CHECK(desc.struct_size == sizeof desc && desc.allow_violations == 0 && desc.catch_up == 1 && desc.reserved == 0);
    CHECK(desc.max_speed == 0.0 && desc.max_acceleration == 0.0 && desc.max_yaw_rate == 0.0);
    CHECK(desc.check_interval == 0.05 && desc.sample_rate == 20.0);

    /* NULL handles and outputs; the output stays untouched on failure. */
    EXPECT(vp4d_plan_smooth(NULL, p, &desc, &sentinel), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "world is NULL") == 0);
    EXPECT(vp4d_plan_smooth(w, NULL, &desc, &sentinel), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "plan is NULL") == 0);
    EXPECT(vp4d_plan_smooth(w, p, &desc, NULL), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "out is NULL") == 0);
    CHECK(sentinel == (vp4d_smooth *)0x1);

    /* Bad options name their field. */
    bad = desc, bad.max_speed = -1.0;
    expect_bad_smooth_desc(w, p, &bad, "desc.max_speed = -1");
    bad = desc, bad.max_acceleration = NAN;
    expect_bad_smooth_desc(w, p, &bad, "desc.max_acceleration = NaN");
    bad = desc, bad.max_yaw_rate = INFINITY;
    expect_bad_smooth_desc(w, p, &bad, "desc.max_yaw_rate = inf");
    bad = desc, bad.check_interval = NAN;
    expect_bad_smooth_desc(w, p, &bad, "check_interval");
    bad = desc, bad.check_interval = 0.0;
    expect_bad_smooth_desc(w, p, &bad, "check_interval");
    bad = desc, bad.check_interval = -0.05;
    expect_bad_smooth_desc(w, p, &bad, "check_interval");
    bad = desc, bad.sample_rate = 0.0;
    expect_bad_smooth_desc(w, p, &bad, "desc.sample_rate = 0");
    bad = desc, bad.sample_rate = NAN;
    expect_bad_smooth_desc(w, p, &bad, "desc.sample_rate = NaN");
    bad = desc, bad.sample_rate = 1001.0;
    expect_bad_smooth_desc(w, p, &bad, "desc.sample_rate = 1001");
    bad = desc, bad.allow_violations = 2;
    expect_bad_smooth_desc(w, p, &bad, "desc.allow_violations = 2");
    bad = desc, bad.catch_up = 2;
    expect_bad_smooth_desc(w, p, &bad, "desc.catch_up = 2");
    bad = desc, bad.struct_size = 4;
    expect_bad_smooth_desc(w, p, &bad, "desc.struct_size = 4");
    CHECK(contains(vp4d_last_error_message(), "sizeof(vp4d_smooth_desc)"));
    bad = desc, bad.struct_size = 0;
    expect_bad_smooth_desc(w, p, &bad, "desc.struct_size = 0");

    /* The drones' own limits (split/seq.yaml: 0.8 m/s, 0.1 rad/s, and the
     * default 3 m/s^2): desc NULL is the defaults. */
    EXPECT(vp4d_plan_smooth(w, p, NULL, &defaults), VP4D_STATUS_OK);
    EXPECT(vp4d_plan_smooth(w, p, &desc, &again), VP4D_STATUS_OK);
    CHECK(defaults != NULL && again != NULL && same_samples(defaults, again, SM_DRONES));
    vp4d_smooth_free(again);
    again = NULL;
    memset(&dinfo, 0, sizeof dinfo);
    EXPECT(vp4d_smooth_get_info(defaults, &dinfo), VP4D_STATUS_INVALID_ARGUMENT); /* struct_size not set */
    CHECK(contains(vp4d_last_error_message(), "info.struct_size = 0") &&
          contains(vp4d_last_error_message(), "sizeof(vp4d_smooth_info)"));
    EXPECT(vp4d_smooth_get_info(defaults, NULL), VP4D_STATUS_NULL_ARGUMENT);
    dinfo.struct_size = sizeof dinfo;
    EXPECT(vp4d_smooth_get_info(NULL, &dinfo), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(vp4d_last_error_message(), "smooth is NULL") == 0);
    EXPECT(vp4d_smooth_get_info(defaults, &dinfo), VP4D_STATUS_OK);
    CHECK(dinfo.struct_size == sizeof dinfo && dinfo.drones == SM_DRONES && dinfo.segments == SM_STEPS - 1);
    CHECK(fabs(dinfo.plan_duration - (SM_STEPS - 1) * step) <= 1e-12);
    CHECK(dinfo.duration >= dinfo.plan_duration - 1e-9 && dinfo.clear == 1 && dinfo.violations == 0);
    CHECK(dinfo.sample_rate == 20.0 && dinfo.max_lag >= 0.0 && dinfo.wall_seconds >= 0.0);
    CHECK(dinfo.retimed_segments <= dinfo.segments && dinfo.fallback_segments <= dinfo.segments * dinfo.drones);
    for (d = 0; d < SM_DRONES; d++) {
        size_t n = 0;
        vp4d_sample *own = fetch_samples(defaults, d, &n);
        CHECK(own != NULL);
        if (own == NULL) continue;
        check_samples(own, n, dinfo.duration, 20.0, 0.8, 3.0, 0.1);
        check_ends(own, n, poses[d], SM_STEPS);
        free(own);
    }

    /* Explicit limits: the smoothing the Rust side repeats. */
    desc.max_speed = SM_MAX_SPEED;
    desc.max_acceleration = SM_MAX_ACCELERATION;
    desc.max_yaw_rate = SM_MAX_YAW_RATE;
    EXPECT(vp4d_plan_smooth(w, p, &desc, &s), VP4D_STATUS_OK);
    info.struct_size = sizeof info;
    EXPECT(vp4d_smooth_get_info(s, &info), VP4D_STATUS_OK);
    CHECK(info.drones == SM_DRONES && info.segments == SM_STEPS - 1 && info.clear == 1 && info.violations == 0);
    CHECK(info.plan_duration == dinfo.plan_duration && info.duration >= info.plan_duration - 1e-9);
    CHECK(info.duration <= dinfo.duration + 1e-9); /* looser limits: no slower */
    CHECK(info.sample_rate == 20.0 && info.retimed_segments <= info.segments);

    /* Knot times: the length protocol, then one per step from 0, rising,
     * never ahead of the plan's clock, the last the end. */
    knots[0] = -1.0;
    EXPECT(vp4d_smooth_get_knot_times(s, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == SM_STEPS);
    len = 0;
    EXPECT(vp4d_smooth_get_knot_times(s, knots, 3, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == SM_STEPS && knots[0] == -1.0);
    EXPECT(vp4d_smooth_get_knot_times(s, knots, SM_STEPS, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_smooth_get_knot_times(NULL, knots, SM_STEPS, &len), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_smooth_get_knot_times(s, knots, SM_STEPS + 1, &len), VP4D_STATUS_OK);
    CHECK(len == SM_STEPS && knots[0] == 0.0 && knots[SM_STEPS - 1] == info.duration);
    for (k = 0; k < SM_STEPS; k++) {
        if (k > 0) CHECK(knots[k] > knots[k - 1]);
        CHECK(knots[k] >= (double)k * step - 1e-9);
        if (knots[k] - (double)k * step > lag) lag = knots[k] - (double)k * step;
        fprintf(out, "knot %zu %.17g\n", k, knots[k]);
    }
    CHECK(fabs(lag - info.max_lag) <= 1e-9);

    /* Samples: the length protocol and its checks. */
    EXPECT(vp4d_smooth_get_samples(s, 0, NULL, 0, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len > 2 && contains(vp4d_last_error_message(), "samples"));
    memset(few, 0x5a, sizeof few);
    memcpy(few_before, few, sizeof few);
    len = 0;
    EXPECT(vp4d_smooth_get_samples(s, 0, few, 2, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len > 2 && memcmp(few, few_before, sizeof few) == 0);
    len = 0; /* a NULL buffer holds nothing, whatever its cap */
    EXPECT(vp4d_smooth_get_samples(s, 0, NULL, 1000000, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
    CHECK(len > 2);
    EXPECT(vp4d_smooth_get_samples(s, 0, few, 2, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_smooth_get_samples(NULL, 0, few, 2, &len), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_smooth_get_samples(s, SM_DRONES, few, 2, &len), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(contains(vp4d_last_error_message(), "drone = 4"));
    for (d = 0; d < SM_DRONES; d++) {
        samples[d] = fetch_samples(s, d, &counts[d]);
        CHECK(samples[d] != NULL);
        if (samples[d] == NULL) continue;
        check_samples(samples[d], counts[d], info.duration, 20.0, SM_MAX_SPEED, SM_MAX_ACCELERATION, SM_MAX_YAW_RATE);
        check_ends(samples[d], counts[d], poses[d], SM_STEPS);
        for (k = 0; k < counts[d]; k++) {
            const vp4d_sample *q = &samples[d][k];
            fprintf(out, "smooth %u %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", d, q->t, q->x, q->y,
                    q->z, q->yaw, q->pitch, q->vx, q->vy, q->vz);
        }
    }

    /* Four threads reading one smoothing: the same samples as serial. */
    {
        samples_job jobs[SM_DRONES];
        pthread_t threads[SM_DRONES];
        for (d = 0; d < SM_DRONES; d++) {
            jobs[d].smooth = s;
            jobs[d].drone = d;
            CHECK(pthread_create(&threads[d], NULL, run_samples, &jobs[d]) == 0);
        }
        for (d = 0; d < SM_DRONES; d++) {
            CHECK(pthread_join(threads[d], NULL) == 0);
            CHECK(jobs[d].samples != NULL && samples[d] != NULL && jobs[d].len == counts[d]);
            if (jobs[d].samples != NULL && samples[d] != NULL && jobs[d].len == counts[d]) {
                CHECK(memcmp(jobs[d].samples, samples[d], counts[d] * sizeof(vp4d_sample)) == 0);
            }
            free(jobs[d].samples);
        }
    }

    /* A clear plan has no violations to list, flagged or not. */
    violation.struct_size = sizeof violation;
    EXPECT(vp4d_smooth_get_violation(s, 0, &violation), VP4D_STATUS_OUT_OF_RANGE);
    CHECK(contains(vp4d_last_error_message(), "index = 0"));
    desc.allow_violations = 1;
    EXPECT(vp4d_plan_smooth(w, p, &desc, &again), VP4D_STATUS_OK);
    info.struct_size = sizeof info;
    EXPECT(vp4d_smooth_get_info(again, &info), VP4D_STATUS_OK);
    CHECK(info.clear == 1 && info.violations == 0);
    EXPECT(vp4d_smooth_get_violation(again, 0, &violation), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_smooth_get_violation(again, 0, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_smooth_get_violation(NULL, 0, &violation), VP4D_STATUS_NULL_ARGUMENT);
    CHECK(same_samples(s, again, SM_DRONES));
    vp4d_smooth_free(again);
    again = NULL;

    /* Stretch only: no segment shorter than the plan's step. */
    desc.allow_violations = 0;
    desc.catch_up = 0;
    EXPECT(vp4d_plan_smooth(w, p, &desc, &again), VP4D_STATUS_OK);
    EXPECT(vp4d_smooth_get_knot_times(again, knots, SM_STEPS, &len), VP4D_STATUS_OK);
    for (k = 1; k < SM_STEPS; k++) CHECK(knots[k] - knots[k - 1] >= step * (1.0 - 1e-9));
    vp4d_smooth_free(again);
    /* Another sample rate: the end stays, the count follows. */
    desc.catch_up = 1;
    desc.sample_rate = 7.0;
    EXPECT(vp4d_plan_smooth(w, p, &desc, &again), VP4D_STATUS_OK);
    dinfo.struct_size = sizeof dinfo;
    EXPECT(vp4d_smooth_get_info(again, &dinfo), VP4D_STATUS_OK);
    CHECK(dinfo.sample_rate == 7.0);
    {
        size_t n = 0;
        vp4d_sample *slow = fetch_samples(again, 0, &n);
        CHECK(slow != NULL);
        if (slow != NULL) {
            check_samples(slow, n, dinfo.duration, 7.0, SM_MAX_SPEED, SM_MAX_ACCELERATION, SM_MAX_YAW_RATE);
            CHECK(slow[n - 1].x == samples[0][counts[0] - 1].x && slow[n - 1].t == samples[0][counts[0] - 1].t);
        }
        free(slow);
    }
    vp4d_smooth_free(again);

    for (d = 0; d < SM_DRONES; d++) free(samples[d]);
    vp4d_smooth_free(s);
    vp4d_smooth_free(defaults);
    vp4d_smooth_free(NULL);
    vp4d_plan_free(p);
    vp4d_world_free(w); /* after the plan: the smoothing did not need it */
}

/* A smoothing that cannot be flown clear: two drones without safety radii
 * may share a start (the builder accepts it), but no two drones may come
 * closer than the meeting distance, and at t = 0 no fallback can part
 * them. Refused by default; flagged and listed with allow_violations. */
static void test_smooth_unsafe(void) {
    double heights[64];
    vp4d_pose2 script[6];
    vp4d_world_builder *b = NULL;
    vp4d_world *w = NULL;
    vp4d_plan *p = NULL;
    vp4d_actor_desc actor;
    vp4d_drone_desc drone;
    vp4d_smooth_desc desc;
    vp4d_smooth *s = (vp4d_smooth *)0x1;
    vp4d_smooth_info info;
    vp4d_violation v, prev;
    uint64_t i;
    int k;
    for (k = 0; k < 64; k++) heights[k] = 0.0;
    for (k = 0; k < 6; k++) {
        script[k].x = 6.5;
        script[k].y = 2.5 + 0.5 * k;
        script[k].yaw = 1.5707963267948966;
    }
    EXPECT(new_builder(heights, 8, 8, 1.0, 6, 1.0, &b), VP4D_STATUS_OK);
    memset(&actor, 0, sizeof actor);
    actor.struct_size = sizeof actor;
    actor.shape = VP4D_SHAPE_BOX;
    actor.length = 0.5;
    actor.width = 0.6;
    actor.height = 1.8;
    actor.poses = script;
    actor.steps = 6;
    EXPECT(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_OK);
    EXPECT(INIT(vp4d_drone_desc_init, &drone), VP4D_STATUS_OK);
    drone.safety_radius = 0.0;
    drone.camera.width = 400;
    drone.camera.height = 300;
    drone.camera.focal_px = 250.0;
    drone.tilt = 1.2;
    drone.start.x = 1.5;
    drone.start.y = 1.5;
    drone.start.z = 4.0;
    drone.max_speed = 2.0;
    drone.max_yaw_rate = 1.0;
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_add_drone(b, &drone), VP4D_STATUS_OK); /* the same start */
    EXPECT(vp4d_world_builder_build(b, &w), VP4D_STATUS_OK);
    vp4d_world_builder_free(b);
    EXPECT(vp4d_plan_run(w, NULL, &p), VP4D_STATUS_OK);

    EXPECT(INIT(vp4d_smooth_desc_init, &desc), VP4D_STATUS_OK);
    EXPECT(vp4d_plan_smooth(w, p, &desc, &s), VP4D_STATUS_INFEASIBLE);
    CHECK(contains(vp4d_last_error_message(), "clearance") &&
          contains(vp4d_last_error_message(), "trajectory 0 at t = 0.00 s") &&
          contains(vp4d_last_error_message(), "trajectory 1's drone"));
    CHECK(s == (vp4d_smooth *)0x1);
    desc.allow_violations = 1;
    s = NULL;
    EXPECT(vp4d_plan_smooth(w, p, &desc, &s), VP4D_STATUS_OK);
    info.struct_size = sizeof info;
    EXPECT(vp4d_smooth_get_info(s, &info), VP4D_STATUS_OK);
    CHECK(info.drones == 2 && info.segments == 5 && info.clear == 0 && info.violations >= 1);
    memset(&v, 0, sizeof v);
    EXPECT(vp4d_smooth_get_violation(s, 0, &v), VP4D_STATUS_INVALID_ARGUMENT); /* struct_size not set */
    CHECK(contains(vp4d_last_error_message(), "sizeof(vp4d_violation)"));
    v.struct_size = sizeof v;
    EXPECT(vp4d_smooth_get_violation(s, 0, &v), VP4D_STATUS_OK);
    CHECK(v.struct_size == sizeof v && v.drone == 0 && v.kind == VP4D_VIOLATION_DRONE && v.other == 1);
    CHECK(v.time == 0.0 && v.distance == 0.0 && v.required > 0.0);
    CHECK(v.x == 1.5 && v.y == 1.5 && v.z == 4.0);
    prev = v;
    for (i = 1; i < info.violations; i++) {
        v.struct_size = sizeof v;
        EXPECT(vp4d_smooth_get_violation(s, i, &v), VP4D_STATUS_OK);
        CHECK(v.kind <= VP4D_VIOLATION_DRONE && v.drone < 2 && v.distance < v.required);
        CHECK(v.time >= 0.0 && v.time <= info.duration + 1e-9);
        CHECK(v.drone > prev.drone || (v.drone == prev.drone && v.time >= prev.time)); /* time order per drone */
        prev = v;
    }
    EXPECT(vp4d_smooth_get_violation(s, info.violations, &v), VP4D_STATUS_OUT_OF_RANGE);
    EXPECT(vp4d_smooth_get_violation(s, (uint64_t)-1, &v), VP4D_STATUS_OUT_OF_RANGE);
    vp4d_smooth_free(s);
    vp4d_plan_free(p);
    vp4d_world_free(w);
}

/* The simulator: an offline and a receding run (no tick budget, so the
 * same on any machine) print `simulate MODE STEPS MEAN COLLISIONS
 * VIOLATIONS` for the Rust side; the info agrees with the view rewards and
 * the JSON; bad descs name their field and leave the output; NULLs. */
static void test_simulate(const char *path) {
    vp4d_world *w = NULL;
    vp4d_simulation *sim = NULL;
    vp4d_simulate_desc desc;
    vp4d_plan_desc plan;
    vp4d_simulation_info info;
    double rewards[64], sum;
    size_t len = 0, k;
    char tiny[8];
    char *json;
    int cancelled = 0, run;
    EXPECT(vp4d_world_load(path, &w), VP4D_STATUS_OK);
    EXPECT(INIT(vp4d_simulate_desc_init, &desc), VP4D_STATUS_OK);
    CHECK(desc.mode == VP4D_SIMULATE_RECEDING && desc.horizon == 10 && desc.budget_ms == 100.0 && desc.safety_filter == 1);
    EXPECT(INIT(vp4d_plan_desc_init, &plan), VP4D_STATUS_OK);
    plan.planner = VP4D_PLANNER_VIEW_SEARCH;
    plan.backend = VP4D_BACKEND_CPU;
    plan.render_scale = 0.05;
    desc.deviation = 0.5;
    desc.seed = 7;
    desc.budget_ms = 0.0;
    desc.horizon = 3;
    for (run = 0; run < 2; run++) {
        desc.mode = run == 0 ? VP4D_SIMULATE_OFFLINE : VP4D_SIMULATE_RECEDING;
        EXPECT(vp4d_simulate(w, &desc, &plan, &sim), VP4D_STATUS_OK);
        memset(&info, 0, sizeof info);
        info.struct_size = (uint32_t)sizeof info;
        EXPECT(vp4d_simulation_get_info(sim, &info), VP4D_STATUS_OK);
        EXPECT(vp4d_simulation_get_view_rewards(sim, rewards, 64, &len), VP4D_STATUS_OK);
        CHECK(len == info.steps && info.steps == 15 && info.drones == 4 && info.mode == desc.mode);
        CHECK(info.has_planned == (run == 0) && (run == 0 ? info.ticks == 0 : info.ticks == 14));
        for (sum = 0.0, k = 0; k < len; k++) sum += rewards[k];
        CHECK(fabs(sum / (double)len - info.realized_mean_view_reward) <= 1e-9 * fabs(sum));
        EXPECT(vp4d_simulation_to_json(sim, tiny, sizeof tiny, &len), VP4D_STATUS_BUFFER_TOO_SMALL);
        json = malloc(len);
        CHECK(json != NULL);
        EXPECT(vp4d_simulation_to_json(sim, json, len, &len), VP4D_STATUS_OK);
        CHECK(contains(json, "\"schema\": \"vp4d-simulation/1\"") && strlen(json) + 1 == len);
        CHECK(contains(json, run == 0 ? "\"mode\": \"offline\"" : "\"mode\": \"receding\""));
        free(json);
        printf("simulate %s %u %.17g %u %u\n", run == 0 ? "offline" : "receding", info.steps,
               info.realized_mean_view_reward, info.collisions, info.actor_safety_violations);
        vp4d_simulation_free(sim);
        sim = NULL;
    }
    /* Bad descs: the field and its value, and no output. */
    desc.horizon = 1;
    sim = (vp4d_simulation *)0x1;
    EXPECT(vp4d_simulate(w, &desc, &plan, &sim), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.horizon = 1") && sim == (vp4d_simulation *)0x1);
    desc.horizon = 3;
    desc.deviation = -1.0;
    EXPECT(vp4d_simulate(w, &desc, &plan, &sim), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "desc.deviation = -1"));
    desc.deviation = 0.5;
    plan.planner = VP4D_PLANNER_FORMATION;
    EXPECT(vp4d_simulate(w, &desc, &plan, &sim), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(contains(vp4d_last_error_message(), "plan.planner"));
    plan.planner = VP4D_PLANNER_VIEW_SEARCH;
    plan.progress = cancel_progress;
    plan.user = &cancelled;
    EXPECT(vp4d_simulate(w, &desc, &plan, &sim), VP4D_STATUS_CANCELLED);
    CHECK(cancelled == 1 && sim == (vp4d_simulation *)0x1);
    /* NULLs. */
    EXPECT(vp4d_simulate(NULL, &desc, NULL, &sim), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_simulate(w, &desc, NULL, NULL), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_simulation_get_info(NULL, &info), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_simulation_get_view_rewards(NULL, rewards, 64, &len), VP4D_STATUS_NULL_ARGUMENT);
    EXPECT(vp4d_simulation_to_json(NULL, tiny, sizeof tiny, &len), VP4D_STATUS_NULL_ARGUMENT);
    vp4d_simulation_free(NULL);
    vp4d_world_free(w);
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
    test_smooth(argv[1], out);
    test_smooth_unsafe();
    test_replanner();
    test_simulate(argv[1]);
    fclose(out);
    if (failures > 0) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all C ABI checks passed\n");
    return 0;
}
