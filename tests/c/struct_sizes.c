/*
 * Every struct that crosses the C ABI with a struct_size, at each of its
 * sizes (its first version's where it grew, its own, and a newer caller's
 * 16 bytes larger), in a heap block of exactly that size followed by a
 * guard region (poisoned under AddressSanitizer, checked byte by byte
 * otherwise).
 *
 * Outputs are filled three times in a row, reusing the struct as callers
 * do: each call must write min(struct_size, vp4d's size) bytes and no more,
 * and say so in struct_size, so that the next call never writes past the
 * caller's struct. Inputs are read up to the caller's size: a larger one
 * whose extra bytes are 0 is accepted, one with a byte set there is
 * refused with INVALID_ARGUMENT naming it, and a size below the first
 * version's is refused.
 *
 * Usage: struct_sizes DIR (a writable folder for the CSV model). Prints one
 * line per struct and size, then "all struct size checks passed".
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vp4d.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define POISON(p, n) ASAN_POISON_MEMORY_REGION((p), (n))
#define UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION((p), (n))
#else
#define POISON(p, n) ((void)(p), (void)(n))
#define UNPOISON(p, n) ((void)(p), (void)(n))
#endif

/* Past every struct: 64 bytes vp4d must never touch. */
#define GUARD 64
#define MARK 0xcd
#define GUARD_BYTE 0xa5

/* The _desc_init functions fill a struct like any output: up to the
 * struct_size the caller sets first. */
#define INIT(fn, d) ((d)->struct_size = (uint32_t)sizeof *(d), fn(d))

static int failures = 0;

#define CHECK(cond)                                                                                       \
    do {                                                                                                  \
        if (!(cond)) {                                                                                    \
            fprintf(stderr, "%s:%d: check failed: %s (last error: %s)\n", __FILE__, __LINE__, #cond,      \
                    vp4d_last_error_message());                                                           \
            failures++;                                                                                   \
        }                                                                                                 \
    } while (0)

#define EXPECT(call, status)                                                                              \
    do {                                                                                                  \
        vp4d_status s_ = (call);                                                                          \
        if (s_ != (status)) {                                                                             \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s (last error: %s)\n", __FILE__, __LINE__,  \
                    #call, vp4d_status_str(s_), vp4d_status_str(status), vp4d_last_error_message());      \
            failures++;                                                                                   \
        }                                                                                                 \
    } while (0)

/* A caller's struct of `size` bytes and the guard after it: the struct
 * filled with MARK, its first 4 bytes struct_size = size. */
static unsigned char *block(size_t size) {
    unsigned char *p = malloc(size + GUARD);
    uint32_t s = (uint32_t)size;
    if (p == NULL) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    memset(p, MARK, size);
    memset(p + size, GUARD_BYTE, GUARD);
    memcpy(p, &s, sizeof s);
    POISON(p + size, GUARD);
    return p;
}

/* Bytes of the guard that changed (0 when none). */
static size_t guard_damage(unsigned char *p, size_t size) {
    size_t k, bad = 0;
    UNPOISON(p + size, GUARD);
    for (k = 0; k < GUARD; k++) bad += p[size + k] != GUARD_BYTE;
    POISON(p + size, GUARD);
    return bad;
}

static void release(unsigned char *p, size_t size) {
    UNPOISON(p + size, GUARD);
    free(p);
}

static uint32_t size_field(const unsigned char *p) {
    uint32_t s;
    memcpy(&s, p, sizeof s);
    return s;
}

typedef vp4d_status (*fill_fn)(void *ctx, void *out);

/* An output struct at the caller's size `size`: three calls, reusing it.
 * vp4d's own size is `own`. */
static void output_at(const char *name, size_t own, size_t size, fill_fn fill, void *ctx) {
    unsigned char *p = block(size);
    size_t written = size < own ? size : own, k, past = 0, marks = 0;
    uint32_t after[3];
    int call;
    for (call = 0; call < 3; call++) {
        EXPECT(fill(ctx, p), VP4D_STATUS_OK);
        after[call] = size_field(p);
        CHECK(after[call] == written);
        past += guard_damage(p, size);
        /* A newer caller's bytes past vp4d's struct keep what they held. */
        for (k = written; k < size; k++) marks += p[k] != MARK;
    }
    CHECK(past == 0 && marks == 0);
    printf("out %-29s caller %3zu bytes, vp4d %3zu: struct_size after 3 calls %u %u %u, bytes written past the "
           "caller's struct %zu, past vp4d's own %zu\n",
           name, size, own, after[0], after[1], after[2], past, marks);
    release(p, size);
}

static void output(const char *name, size_t own, size_t first, fill_fn fill, void *ctx) {
    unsigned char *p;
    if (first < own) output_at(name, own, first, fill, ctx);
    output_at(name, own, own, fill, ctx);
    output_at(name, own, own + 16, fill, ctx);
    /* Too small: refused, nothing written. */
    p = block(first - 4);
    EXPECT(fill(ctx, p), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(strstr(vp4d_last_error_message(), "struct_size") != NULL);
    CHECK(size_field(p) == first - 4 && p[4] == MARK && guard_damage(p, first - 4) == 0);
    release(p, first - 4);
}

/* An input struct: `init` writes a valid one of vp4d's size; it is then
 * passed at the first size (where that is smaller), at its own, at 16 bytes
 * more (zeros: accepted; a byte set: refused) and 4 bytes short. */
typedef void (*init_fn)(void *ctx, void *desc);

static vp4d_status input_at(init_fn init, fill_fn use, void *ctx, size_t own, size_t size, int dirty) {
    unsigned char *p = block(size);
    unsigned char *full = calloc(1, own + 16);
    vp4d_status s;
    uint32_t sz = (uint32_t)size;
    init(ctx, full);
    memcpy(p, full, size < own ? size : own);
    if (size > own) memset(p + own, 0, size - own);
    if (dirty) p[own + 5] = 1;
    memcpy(p, &sz, sizeof sz);
    s = use(ctx, p);
    CHECK(guard_damage(p, size) == 0);
    release(p, size);
    free(full);
    return s;
}

static void input(const char *name, size_t own, size_t first, init_fn init, fill_fn use, void *ctx) {
    if (first < own) EXPECT(input_at(init, use, ctx, own, first, 0), VP4D_STATUS_OK);
    EXPECT(input_at(init, use, ctx, own, own, 0), VP4D_STATUS_OK);
    EXPECT(input_at(init, use, ctx, own, own + 16, 0), VP4D_STATUS_OK);
    EXPECT(input_at(init, use, ctx, own, own + 16, 1), VP4D_STATUS_INVALID_ARGUMENT);
    CHECK(strstr(vp4d_last_error_message(), "not 0") != NULL);
    EXPECT(input_at(init, use, ctx, own, first - 4, 0), VP4D_STATUS_INVALID_ARGUMENT);
    if (first < own) printf("in  %-22s sizes %zu (first version), ", name, first);
    else printf("in  %-22s sizes ", name);
    printf("%zu, %zu (zeros past vp4d's) accepted; a byte set past it and %zu refused\n", own, own + 16, first - 4);
}

/* The objects the calls run on. */
struct ctx {
    vp4d_world *world;
    vp4d_world_builder *builder;
    vp4d_plan *plan;
    vp4d_smooth *smooth;
    vp4d_replanner *replanner;
    vp4d_simulation *simulation;
    vp4d_image_model *model;
    vp4d_grouping *grouping;
    vp4d_pose2 script[4];
    vp4d_pose poses[8];
    double cube[24];
    uint32_t cube_ix[36];
};

#define CTX(v) struct ctx *c = (struct ctx *)(v)

/* Outputs. */
static vp4d_status world_info(void *v, void *out) {
    CTX(v);
    return vp4d_world_get_info(c->world, out);
}
static vp4d_status world_drone(void *v, void *out) {
    CTX(v);
    return vp4d_world_get_drone(c->world, 1, out);
}
static vp4d_status plan_summary(void *v, void *out) {
    CTX(v);
    return vp4d_plan_get_summary(c->plan, out);
}
static vp4d_status evaluate_summary(void *v, void *out) {
    CTX(v);
    return vp4d_evaluate(c->world, c->poses, 8, NULL, 0, out);
}
static vp4d_status replanner_info(void *v, void *out) {
    CTX(v);
    return vp4d_replanner_get_info(c->replanner, out);
}
static vp4d_status smooth_info(void *v, void *out) {
    CTX(v);
    return vp4d_smooth_get_info(c->smooth, out);
}
static vp4d_status smooth_violation(void *v, void *out) {
    CTX(v);
    return vp4d_smooth_get_violation(c->smooth, 0, out);
}
static vp4d_status simulation_info(void *v, void *out) {
    CTX(v);
    return vp4d_simulation_get_info(c->simulation, out);
}
static vp4d_status model_info(void *v, void *out) {
    CTX(v);
    return vp4d_image_model_get_info(c->model, out);
}
static vp4d_status grouping_info(void *v, void *out) {
    CTX(v);
    return vp4d_grouping_get_info(c->grouping, out);
}

/* The _desc_init functions fill their struct like any output. */
#define INIT_FILL(name)                                   \
    static vp4d_status name##_fill(void *v, void *out) { \
        (void)v;                                          \
        return vp4d_##name##_init(out);                   \
    }
INIT_FILL(world_builder_desc)
INIT_FILL(drone_desc)
INIT_FILL(actor_desc)
INIT_FILL(mesh_actor_desc)
INIT_FILL(coverage_desc)
INIT_FILL(plan_desc)
INIT_FILL(trajectory_desc)
INIT_FILL(replanner_desc)
INIT_FILL(simulate_desc)
INIT_FILL(smooth_desc)
INIT_FILL(export_desc)
INIT_FILL(cluster_desc)

/* Inputs: each init fills a valid descriptor, each use passes it. */
static void init_builder(void *v, void *d) {
    vp4d_world_builder_desc *b = d;
    (void)v;
    INIT(vp4d_world_builder_desc_init, (vp4d_world_builder_desc *)b);
    b->map_nx = 8;
    b->map_ny = 8;
    b->steps = 4;
}
static vp4d_status use_builder(void *v, void *d) {
    vp4d_world_builder *b = NULL;
    vp4d_status s = vp4d_world_builder_new(d, &b);
    (void)v;
    vp4d_world_builder_free(b);
    return s;
}
static void init_drone(void *v, void *d) {
    vp4d_drone_desc *x = d;
    (void)v;
    INIT(vp4d_drone_desc_init, (vp4d_drone_desc *)x);
    x->camera.width = 64;
    x->camera.height = 48;
    x->camera.focal_px = 50.0;
    x->tilt = 1.2;
    x->start.x = 1.5;
    x->start.y = 1.5;
    x->start.z = 3.0;
    x->safety_radius = 0.0;
}
static vp4d_status use_drone(void *v, void *d) {
    CTX(v);
    return vp4d_world_builder_add_drone(c->builder, d);
}
static void init_actor(void *v, void *d) {
    CTX(v);
    vp4d_actor_desc *a = d;
    INIT(vp4d_actor_desc_init, (vp4d_actor_desc *)a);
    a->poses = c->script;
    a->steps = 4;
}
static vp4d_status use_actor(void *v, void *d) {
    CTX(v);
    return vp4d_world_builder_add_actor(c->builder, d);
}
static void init_mesh_actor(void *v, void *d) {
    CTX(v);
    vp4d_mesh_actor_desc *a = d;
    INIT(vp4d_mesh_actor_desc_init, (vp4d_mesh_actor_desc *)a);
    a->vertices = c->cube;
    a->vertex_count = 8;
    a->indices = c->cube_ix;
    a->triangle_count = 12;
    a->poses = c->script;
    a->steps = 4;
}
static vp4d_status use_mesh_actor(void *v, void *d) {
    CTX(v);
    return vp4d_world_builder_add_mesh_actor(c->builder, d);
}
static void init_coverage(void *v, void *d) {
    (void)v;
    INIT(vp4d_coverage_desc_init, (vp4d_coverage_desc *)d);
    ((vp4d_coverage_desc *)d)->backend = VP4D_BACKEND_CPU;
}
static vp4d_status use_coverage(void *v, void *d) {
    CTX(v);
    vp4d_coverage *e = NULL;
    vp4d_status s = vp4d_coverage_new(c->world, d, &e);
    vp4d_coverage_free(e);
    return s;
}
static void init_plan(void *v, void *d) {
    (void)v;
    INIT(vp4d_plan_desc_init, (vp4d_plan_desc *)d);
    ((vp4d_plan_desc *)d)->planner = VP4D_PLANNER_SEQUENTIAL;
    ((vp4d_plan_desc *)d)->backend = VP4D_BACKEND_CPU;
}
static vp4d_status use_plan(void *v, void *d) {
    CTX(v);
    vp4d_plan *p = NULL;
    vp4d_status s = vp4d_plan_run(c->world, d, &p);
    vp4d_plan_free(p);
    return s;
}
static void init_trajectory(void *v, void *d) {
    (void)v;
    INIT(vp4d_trajectory_desc_init, (vp4d_trajectory_desc *)d);
}
/* An array of two trajectories at the caller's stride. */
static vp4d_status use_trajectories(void *v, void *d) {
    CTX(v);
    vp4d_trajectory_desc first;
    uint32_t stride;
    unsigned char *two;
    vp4d_status s;
    vp4d_plan_summary summary;
    memcpy(&stride, d, sizeof stride);
    summary.struct_size = sizeof summary;
    if (stride < sizeof first) return vp4d_evaluate_trajectories(c->world, d, 1, NULL, 0, &summary);
    two = block(2 * (size_t)stride);
    memcpy(two, d, stride);
    memcpy(two + stride, d, stride);
    memcpy(&first, d, sizeof first);
    first.poses = c->poses;
    first.poses_len = 4;
    memcpy(two, &first, sizeof first);
    first.drone = 1;
    first.poses = c->poses + 4;
    memcpy(two + stride, &first, sizeof first);
    summary.struct_size = sizeof summary;
    s = vp4d_evaluate_trajectories(c->world, (const vp4d_trajectory_desc *)two, 2, NULL, 0, &summary);
    CHECK(guard_damage(two, 2 * (size_t)stride) == 0);
    if (s == VP4D_STATUS_OK) CHECK(summary.drones == 2 && summary.steps == 4);
    release(two, 2 * (size_t)stride);
    return s;
}
static void init_replanner(void *v, void *d) {
    (void)v;
    INIT(vp4d_replanner_desc_init, (vp4d_replanner_desc *)d);
    ((vp4d_replanner_desc *)d)->horizon = 3;
}
static vp4d_status use_replanner(void *v, void *d) {
    CTX(v);
    vp4d_replanner *r = NULL;
    vp4d_status s = vp4d_replanner_new(c->world, d, &r);
    vp4d_replanner_free(r);
    return s;
}
/* A receding simulation with no tick budget, planned by the sequential
 * planner on the CPU (init_plan's). */
static void init_simulate(void *v, void *d) {
    vp4d_simulate_desc *x = d;
    (void)v;
    INIT(vp4d_simulate_desc_init, (vp4d_simulate_desc *)x);
    x->horizon = 3;
    x->budget_ms = 0.0;
    x->deviation = 0.2;
    x->seed = 3;
}
static vp4d_status use_simulate(void *v, void *d) {
    CTX(v);
    vp4d_plan_desc pd;
    vp4d_simulation *sim = NULL;
    vp4d_status s;
    init_plan(NULL, &pd);
    s = vp4d_simulate(c->world, d, &pd, &sim);
    if (s == VP4D_STATUS_OK) {
        vp4d_simulation_info si;
        si.struct_size = sizeof si;
        EXPECT(vp4d_simulation_get_info(sim, &si), VP4D_STATUS_OK);
        CHECK(si.mode == VP4D_SIMULATE_RECEDING && si.steps == 4 && si.ticks == 3 && si.seed == 3);
    }
    vp4d_simulation_free(sim);
    return s;
}
static void init_smooth(void *v, void *d) {
    (void)v;
    INIT(vp4d_smooth_desc_init, (vp4d_smooth_desc *)d);
    ((vp4d_smooth_desc *)d)->allow_violations = 1;
}
static vp4d_status use_smooth(void *v, void *d) {
    CTX(v);
    vp4d_smooth *s = NULL;
    vp4d_status st = vp4d_plan_smooth(c->world, c->plan, d, &s);
    vp4d_smooth_free(s);
    return st;
}
static void init_export(void *v, void *d) {
    (void)v;
    INIT(vp4d_export_desc_init, (vp4d_export_desc *)d);
    ((vp4d_export_desc *)d)->format = VP4D_EXPORT_JSON;
    ((vp4d_export_desc *)d)->rate = 5.0;
}
static vp4d_status use_export(void *v, void *d) {
    CTX(v);
    size_t len = 0;
    /* The length query: it validates the whole desc and writes nothing but len. */
    vp4d_status s = vp4d_smooth_export(c->world, c->smooth, d, NULL, 0, &len);
    return s == VP4D_STATUS_BUFFER_TOO_SMALL && len > 0 ? VP4D_STATUS_OK : s;
}
static void init_cluster(void *v, void *d) {
    (void)v;
    INIT(vp4d_cluster_desc_init, (vp4d_cluster_desc *)d);
    ((vp4d_cluster_desc *)d)->method = VP4D_CLUSTER_SEQUENCE;
    ((vp4d_cluster_desc *)d)->size = 2;
}
static vp4d_status use_cluster(void *v, void *d) {
    CTX(v);
    vp4d_grouping *g = NULL;
    vp4d_status s = vp4d_cluster_run(c->model, d, &g);
    vp4d_grouping_free(g);
    return s;
}

static const uint32_t CUBE_QUADS[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

int main(int argc, char **argv) {
    struct ctx c;
    char csv[4096];
    FILE *f;
    int k, i;
    vp4d_drone_desc drone;
    vp4d_actor_desc actor;
    vp4d_world_builder_desc world;
    vp4d_smooth_desc smooth;
    vp4d_pose now[2];
    if (argc != 2) {
        fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 2;
    }
    memset(&c, 0, sizeof c);
    for (k = 0; k < 4; k++) {
        c.script[k].x = 5.5;
        c.script[k].y = 2.5 + 0.5 * k;
        c.script[k].yaw = 1.5707963267948966;
    }
    for (k = 0; k < 8; k++) {
        c.cube[3 * k] = (k & 1) ? 0.3 : -0.3;
        c.cube[3 * k + 1] = (k & 2) ? 0.3 : -0.3;
        c.cube[3 * k + 2] = (k & 4) ? 1.0 : 0.0;
    }
    for (k = 0; k < 6; k++) {
        const uint32_t *q = CUBE_QUADS[k];
        uint32_t t[6];
        t[0] = q[0], t[1] = q[1], t[2] = q[2], t[3] = q[0], t[4] = q[2], t[5] = q[3];
        for (i = 0; i < 6; i++) c.cube_ix[6 * k + i] = t[i];
    }
    /* A world of two drones at one start (so that the smoothing has
     * violations) and a box actor walking past them. */
    init_builder(NULL, &world);
    EXPECT(vp4d_world_builder_new(&world, &c.builder), VP4D_STATUS_OK);
    init_actor(&c, &actor);
    EXPECT(vp4d_world_builder_add_actor(c.builder, &actor), VP4D_STATUS_OK);
    init_drone(NULL, &drone);
    EXPECT(vp4d_world_builder_add_drone(c.builder, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_add_drone(c.builder, &drone), VP4D_STATUS_OK);
    EXPECT(vp4d_world_builder_build(c.builder, &c.world), VP4D_STATUS_OK);
    vp4d_world_builder_free(c.builder);
    /* A second builder for the input descriptors that add to one. */
    EXPECT(vp4d_world_builder_new(&world, &c.builder), VP4D_STATUS_OK);
    {
        vp4d_plan_desc pd;
        init_plan(NULL, &pd);
        EXPECT(vp4d_plan_run(c.world, &pd, &c.plan), VP4D_STATUS_OK);
    }
    init_smooth(NULL, &smooth);
    EXPECT(vp4d_plan_smooth(c.world, c.plan, &smooth, &c.smooth), VP4D_STATUS_OK);
    {
        vp4d_smooth_info si;
        si.struct_size = sizeof si;
        EXPECT(vp4d_smooth_get_info(c.smooth, &si), VP4D_STATUS_OK);
        CHECK(si.violations > 0);
    }
    for (k = 0; k < 8; k++) {
        c.poses[k].x = 1.5;
        c.poses[k].y = 1.5 + (k >= 4 ? 2.0 : 0.0);
        c.poses[k].z = 3.0;
        c.poses[k].yaw = 0.0;
    }
    {
        vp4d_replanner_desc rd;
        init_replanner(NULL, &rd);
        EXPECT(vp4d_replanner_new(c.world, &rd, &c.replanner), VP4D_STATUS_OK);
        now[0] = c.poses[0];
        now[1] = c.poses[4];
        EXPECT(vp4d_replanner_observe(c.replanner, 0.0, now, 2, c.script, 1), VP4D_STATUS_OK);
        EXPECT(vp4d_replanner_tick(c.replanner, 0.0), VP4D_STATUS_OK);
    }
    {
        vp4d_simulate_desc sd;
        vp4d_plan_desc pd;
        init_simulate(NULL, &sd);
        init_plan(NULL, &pd);
        EXPECT(vp4d_simulate(c.world, &sd, &pd, &c.simulation), VP4D_STATUS_OK);
    }
    snprintf(csv, sizeof csv, "%s/poses.csv", argv[1]);
    f = fopen(csv, "w");
    if (f == NULL) {
        fprintf(stderr, "cannot write %s\n", csv);
        return 2;
    }
    fprintf(f, "name,x,y,z,qw,qx,qy,qz\n");
    for (k = 0; k < 6; k++) fprintf(f, "img%d,%d,0,10,0,1,0,0\n", k, k);
    fclose(f);
    EXPECT(vp4d_image_model_load(csv, &c.model), VP4D_STATUS_OK);
    {
        vp4d_cluster_desc cd;
        init_cluster(NULL, &cd);
        EXPECT(vp4d_cluster_run(c.model, &cd, &c.grouping), VP4D_STATUS_OK);
    }
    if (failures) {
        fprintf(stderr, "%d checks failed while setting up\n", failures);
        return 1;
    }

    output("vp4d_world_info", sizeof(vp4d_world_info), sizeof(vp4d_world_info), world_info, &c);
    output("vp4d_drone_desc", sizeof(vp4d_drone_desc), VP4D_DRONE_DESC_SIZE_V1, world_drone, &c);
    output("vp4d_plan_summary", sizeof(vp4d_plan_summary), VP4D_PLAN_SUMMARY_SIZE_V1, plan_summary, &c);
    output("vp4d_plan_summary", sizeof(vp4d_plan_summary), VP4D_PLAN_SUMMARY_SIZE_V1, evaluate_summary, &c);
    output("vp4d_replanner_info", sizeof(vp4d_replanner_info), sizeof(vp4d_replanner_info), replanner_info, &c);
    output("vp4d_smooth_info", sizeof(vp4d_smooth_info), sizeof(vp4d_smooth_info), smooth_info, &c);
    output("vp4d_violation", sizeof(vp4d_violation), sizeof(vp4d_violation), smooth_violation, &c);
    output("vp4d_simulation_info", sizeof(vp4d_simulation_info), sizeof(vp4d_simulation_info), simulation_info,
           &c);
    output("vp4d_image_model_info", sizeof(vp4d_image_model_info), sizeof(vp4d_image_model_info), model_info, &c);
    output("vp4d_grouping_info", sizeof(vp4d_grouping_info), sizeof(vp4d_grouping_info), grouping_info, &c);

#define INIT_OUT(name, first) output("vp4d_" #name " (init)", sizeof(vp4d_##name), (first), name##_fill, &c)
    INIT_OUT(world_builder_desc, sizeof(vp4d_world_builder_desc));
    INIT_OUT(drone_desc, VP4D_DRONE_DESC_SIZE_V1);
    INIT_OUT(actor_desc, sizeof(vp4d_actor_desc));
    INIT_OUT(mesh_actor_desc, VP4D_MESH_ACTOR_DESC_SIZE_V1);
    INIT_OUT(coverage_desc, sizeof(vp4d_coverage_desc));
    INIT_OUT(plan_desc, VP4D_PLAN_DESC_SIZE_V1);
    INIT_OUT(trajectory_desc, sizeof(vp4d_trajectory_desc));
    INIT_OUT(replanner_desc, VP4D_REPLANNER_DESC_SIZE_V1);
    INIT_OUT(simulate_desc, sizeof(vp4d_simulate_desc));
    INIT_OUT(smooth_desc, sizeof(vp4d_smooth_desc));
    INIT_OUT(export_desc, sizeof(vp4d_export_desc));
    INIT_OUT(cluster_desc, sizeof(vp4d_cluster_desc));

    input("vp4d_world_builder_desc", sizeof(vp4d_world_builder_desc), sizeof(vp4d_world_builder_desc),
          init_builder, use_builder, &c);
    input("vp4d_drone_desc", sizeof(vp4d_drone_desc), VP4D_DRONE_DESC_SIZE_V1, init_drone, use_drone, &c);
    input("vp4d_actor_desc", sizeof(vp4d_actor_desc), sizeof(vp4d_actor_desc), init_actor, use_actor, &c);
    input("vp4d_mesh_actor_desc", sizeof(vp4d_mesh_actor_desc), VP4D_MESH_ACTOR_DESC_SIZE_V1, init_mesh_actor,
          use_mesh_actor, &c);
    input("vp4d_coverage_desc", sizeof(vp4d_coverage_desc), sizeof(vp4d_coverage_desc), init_coverage,
          use_coverage, &c);
    input("vp4d_plan_desc", sizeof(vp4d_plan_desc), VP4D_PLAN_DESC_SIZE_V1, init_plan, use_plan, &c);
    input("vp4d_trajectory_desc", sizeof(vp4d_trajectory_desc), sizeof(vp4d_trajectory_desc), init_trajectory,
          use_trajectories, &c);
    input("vp4d_replanner_desc", sizeof(vp4d_replanner_desc), VP4D_REPLANNER_DESC_SIZE_V1, init_replanner,
          use_replanner, &c);
    input("vp4d_simulate_desc", sizeof(vp4d_simulate_desc), sizeof(vp4d_simulate_desc), init_simulate,
          use_simulate, &c);
    input("vp4d_smooth_desc", sizeof(vp4d_smooth_desc), sizeof(vp4d_smooth_desc), init_smooth, use_smooth, &c);
    input("vp4d_export_desc", sizeof(vp4d_export_desc), sizeof(vp4d_export_desc), init_export, use_export, &c);
    input("vp4d_cluster_desc", sizeof(vp4d_cluster_desc), sizeof(vp4d_cluster_desc), init_cluster, use_cluster,
          &c);

    vp4d_grouping_free(c.grouping);
    vp4d_image_model_free(c.model);
    vp4d_simulation_free(c.simulation);
    vp4d_replanner_free(c.replanner);
    vp4d_smooth_free(c.smooth);
    vp4d_plan_free(c.plan);
    vp4d_world_builder_free(c.builder);
    vp4d_world_free(c.world);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all struct size checks passed\n");
    return 0;
}
