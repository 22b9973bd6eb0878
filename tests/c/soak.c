/* A soak of vp4d's C ABI, run by tests/soak.rs: worlds (loaded from files
 * and built with the builder), CPU coverage engines and sequential plans
 * are created, used and freed over and over from 8 threads at once, and
 * every result must equal, bit for bit, what one serial run of the same
 * input gave; between rounds the process's resident memory and heap in use
 * are printed so that the Rust side can check that they return to their
 * baseline. Built with cc -std=c99 -Wall -Wextra -Wpedantic -Werror,
 * linked statically.
 *
 * Usage: soak ROUNDS ITERATIONS [SCENARIO...]
 * The inputs are the scenario files and then a world built in code. Each
 * round starts 8 threads; thread k runs ITERATIONS iterations, iteration i
 * on input (k + i) mod inputs, so that every input runs on several threads
 * at once. Prints, in this order:
 *   mmap_threshold_fixed=1                 (glibc's mallopt; see main)
 *   thp_disabled=1                         (no transparent huge pages)
 *   reference INPUT NAME steps=S drones=D reward=HEX rewards=HEX poses=HEX
 *     pixels=HEX records=N json=1          (the serial run of each input;
 *     HEX: the 64 bits of the mean view reward, FNV-1a hashes of the bits of
 *     the per-step rewards, of every trajectory pose and of the batch
 *     queries' pixel counts; records: faces seen over all single queries;
 *     json: the plan's JSON was written)
 *   round R runs=N rss_before_kib=A rss_after_kib=B heap_before_kib=C
 *     heap_after_kib=D mismatches=M seconds=S
 *     (resident memory after malloc_trim(0), and the heap in use, before
 *     the round's threads start and after they are joined)
 *   soak threads=8 rounds=R iterations=N runs=T seconds=S
 *   soak passed                            (only when nothing differed)
 * VP4D_SOAK_LEAK=1 makes every run skip freeing its plan and engine: the
 * negative control that shows the memory checks can fail. */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <malloc.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include "vp4d.h"

/* The _desc_init functions fill a struct like any output: up to the
 * struct_size the caller sets first. */
#define INIT(fn, d) ((d)->struct_size = (uint32_t)sizeof *(d), fn(d))

#define THREADS 8
#define MAX_INPUTS 8

/* What one run of an input gives; only 64-bit fields, so that memcmp
 * compares values and never padding. */
typedef struct {
    uint64_t steps;
    uint64_t drones;
    uint64_t reward_bits;
    uint64_t rewards_hash;
    uint64_t poses_hash;
    uint64_t pixels_hash;
    uint64_t records;
    uint64_t json_written;
} result;

typedef struct {
    const char *path; /* NULL: the built world */
    const char *name;
} input;

static input inputs[MAX_INPUTS];
static result references[MAX_INPUTS];
static size_t input_count = 0;
static int leak = 0;

static uint64_t fnv1a(uint64_t h, const void *data, size_t len) {
    const unsigned char *p = data;
    size_t i;
    for (i = 0; i < len; i++) {
        h ^= p[i];
        h *= 0x100000001b3u;
    }
    return h;
}

#define FNV_OFFSET 0xcbf29ce484222325u

static uint64_t bits(double v) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

/* A 12 x 12 m map with a 6 m block and a low wall, a box actor walking
 * east and an 8-sided cylinder walking north, two drones at 5 m. */
static vp4d_status build_world(vp4d_world **out) {
    enum { NX = 12, NY = 12, HORIZON = 8 };
    double heights[NX * NY];
    vp4d_pose2 east[HORIZON], north[HORIZON];
    vp4d_actor_desc actor;
    vp4d_drone_desc drone;
    vp4d_world_builder_desc world;
    vp4d_world_builder *b = NULL;
    vp4d_status s;
    int i;
    for (i = 0; i < NX * NY; i++) heights[i] = 0.0;
    heights[6 * NY + 6] = heights[6 * NY + 7] = heights[7 * NY + 6] = heights[7 * NY + 7] = 6.0;
    heights[3 * NY + 9] = heights[4 * NY + 9] = 1.5;
    for (i = 0; i < HORIZON; i++) {
        east[i].x = 2.5 + 0.8 * i;
        east[i].y = 4.0;
        east[i].yaw = 0.0;
        north[i].x = 9.5;
        north[i].y = 2.0 + 0.9 * i;
        north[i].yaw = 1.5707963267948966;
    }
    s = INIT(vp4d_world_builder_desc_init, &world);
    if (s != VP4D_STATUS_OK) return s;
    world.heights = heights;
    world.map_nx = NX;
    world.map_ny = NY;
    world.steps = HORIZON;
    s = vp4d_world_builder_new(&world, &b);
    if (s != VP4D_STATUS_OK) return s;
    s = INIT(vp4d_actor_desc_init, &actor);
    actor.shape = VP4D_SHAPE_BOX;
    actor.box_faces = VP4D_BOX_FACES_SIDES;
    actor.length = 0.6;
    actor.width = 0.5;
    actor.height = 1.8;
    actor.safety_radius = 0.5;
    actor.poses = east;
    actor.steps = HORIZON;
    if (s == VP4D_STATUS_OK) s = vp4d_world_builder_add_actor(b, &actor);
    actor.shape = VP4D_SHAPE_CYLINDER;
    actor.sides = 8;
    actor.radius = 0.35;
    actor.poses = north;
    if (s == VP4D_STATUS_OK) s = vp4d_world_builder_add_actor(b, &actor);
    if (s == VP4D_STATUS_OK) s = INIT(vp4d_drone_desc_init, &drone);
    drone.camera.width = 640;
    drone.camera.height = 480;
    drone.camera.focal_px = 500.0;
    drone.tilt = 1.2;
    drone.max_speed = 1.5;
    drone.max_yaw_rate = 0.8;
    drone.safety_radius = 0.4;
    drone.start.x = 1.5;
    drone.start.y = 1.5;
    drone.start.z = 5.0;
    drone.start.yaw = 0.7853981633974483;
    if (s == VP4D_STATUS_OK) s = vp4d_world_builder_add_drone(b, &drone);
    drone.start.x = 10.5;
    drone.start.y = 10.5;
    drone.start.yaw = -2.356194490192345;
    if (s == VP4D_STATUS_OK) s = vp4d_world_builder_add_drone(b, &drone);
    if (s == VP4D_STATUS_OK) s = vp4d_world_builder_build(b, out);
    vp4d_world_builder_free(b);
    return s;
}

#define TRY(call)                                                                                 \
    do {                                                                                          \
        vp4d_status s_ = (call);                                                                  \
        if (s_ != VP4D_STATUS_OK) {                                                               \
            fprintf(stderr, "%s: %s failed: %s: %s\n", in->name, #call, vp4d_status_str(s_),      \
                    vp4d_last_error_message());                                                   \
            goto done;                                                                            \
        }                                                                                         \
    } while (0)

/* One run: load or build the world, plan it, free the world (engines and
 * plans hold what they need), query the engine at every planned pose one
 * by one and in batches, export the plan as JSON; 0 on success. */
static int run_input(const input *in, result *r) {
    vp4d_world *w = NULL;
    vp4d_coverage *e = NULL;
    vp4d_plan *p = NULL;
    vp4d_world_info info;
    vp4d_coverage_desc cdesc;
    vp4d_plan_desc pdesc;
    vp4d_plan_summary summary;
    vp4d_pose *poses = NULL;
    uint32_t *steps = NULL;
    double *rewards = NULL, *pixels = NULL;
    vp4d_face_coverage *faces = NULL;
    char *json = NULL;
    size_t len = 0, t;
    uint32_t d;
    int ok = 0;
    memset(r, 0, sizeof *r);
    if (in->path) {
        TRY(vp4d_world_load(in->path, &w));
    } else {
        TRY(build_world(&w));
    }
    memset(&info, 0, sizeof info);
    info.struct_size = 4;
    /* A failure on purpose: each thread's last-error text is allocated
     * here and must be freed when the thread exits. */
    if (vp4d_world_get_info(w, &info) != VP4D_STATUS_INVALID_ARGUMENT ||
        strstr(vp4d_last_error_message(), "info.struct_size = 4") == NULL) {
        fprintf(stderr, "%s: a short info.struct_size was not refused\n", in->name);
        goto done;
    }
    info.struct_size = sizeof info;
    TRY(vp4d_world_get_info(w, &info));
    r->steps = info.steps;
    r->drones = info.drones;

    TRY(INIT(vp4d_plan_desc_init, &pdesc));
    pdesc.planner = VP4D_PLANNER_SEQUENTIAL;
    pdesc.backend = VP4D_BACKEND_CPU;
    TRY(vp4d_plan_run(w, &pdesc, &p));
    TRY(INIT(vp4d_coverage_desc_init, &cdesc));
    cdesc.backend = VP4D_BACKEND_CPU;
    TRY(vp4d_coverage_new(w, &cdesc, &e));
    vp4d_world_free(w);
    w = NULL;

    memset(&summary, 0, sizeof summary);
    summary.struct_size = sizeof summary;
    TRY(vp4d_plan_get_summary(p, &summary));
    r->reward_bits = bits(summary.mean_view_reward);
    rewards = malloc(info.steps * sizeof *rewards);
    poses = malloc(info.steps * sizeof *poses);
    steps = malloc(info.steps * sizeof *steps);
    pixels = malloc((size_t)info.steps * info.faces * sizeof *pixels);
    faces = malloc((info.faces ? info.faces : 1) * sizeof *faces);
    if (!rewards || !poses || !steps || !pixels || !faces) {
        fprintf(stderr, "%s: out of memory\n", in->name);
        goto done;
    }
    TRY(vp4d_plan_get_view_rewards(p, rewards, info.steps, &len));
    r->rewards_hash = fnv1a(FNV_OFFSET, rewards, len * sizeof *rewards);
    r->poses_hash = r->pixels_hash = FNV_OFFSET;
    for (t = 0; t < info.steps; t++) steps[t] = (uint32_t)t;
    for (d = 0; d < info.drones; d++) {
        TRY(vp4d_plan_get_trajectory(p, d, poses, info.steps, &len));
        r->poses_hash = fnv1a(r->poses_hash, poses, len * sizeof *poses);
        for (t = 0; t < info.steps; t++) {
            TRY(vp4d_coverage_query(e, d, (uint32_t)t, &poses[t], faces, info.faces, &len));
            r->records += len;
        }
        TRY(vp4d_coverage_query_batch(e, d, poses, steps, info.steps, pixels, (size_t)info.steps * info.faces,
                                      &len));
        r->pixels_hash = fnv1a(r->pixels_hash, pixels, len * sizeof *pixels);
    }
    /* The JSON holds the planning time, so only its presence is compared. */
    if (vp4d_plan_to_json(p, NULL, 0, &len) != VP4D_STATUS_BUFFER_TOO_SMALL || len < 2) {
        fprintf(stderr, "%s: vp4d_plan_to_json gave no length\n", in->name);
        goto done;
    }
    json = malloc(len);
    if (!json) goto done;
    TRY(vp4d_plan_to_json(p, json, len, &len));
    if (json[0] != '{' || json[len - 1] != '\0') {
        fprintf(stderr, "%s: the plan's JSON is malformed\n", in->name);
        goto done;
    }
    r->json_written = 1;
    ok = 1;
done:
    free(json);
    free(faces);
    free(pixels);
    free(steps);
    free(poses);
    free(rewards);
    vp4d_world_free(w);
    if (!leak) {
        vp4d_coverage_free(e);
        vp4d_plan_free(p);
    }
    return ok ? 0 : 1;
}

typedef struct {
    int thread;
    long iterations;
    long runs;
    long mismatches;
} job;

static void *soak_thread(void *arg) {
    job *j = arg;
    long i;
    for (i = 0; i < j->iterations; i++) {
        size_t k = ((size_t)j->thread + (size_t)i) % input_count;
        result r;
        j->runs++;
        if (run_input(&inputs[k], &r) != 0 || memcmp(&r, &references[k], sizeof r) != 0) {
            fprintf(stderr, "thread %d iteration %ld: %s differs from its serial run\n", j->thread, i,
                    inputs[k].name);
            j->mismatches++;
        }
    }
    return NULL;
}

/* Bytes of heap in use (every arena, and blocks of their own mappings):
 * exact, where resident memory counts whole pages. */
static long heap_kib(void) {
    struct mallinfo2 mi = mallinfo2();
    return (long)((mi.uordblks + mi.hblkhd) / 1024);
}

/* Resident memory in KiB, after giving freed heap pages back to the system
 * (free() keeps them in glibc's arenas otherwise, and they would count). */
static long resident_kib(void) {
    long size = 0, resident = -1;
    FILE *f;
    malloc_trim(0);
    f = fopen("/proc/self/statm", "r");
    if (f == NULL) return -1;
    if (fscanf(f, "%ld %ld", &size, &resident) != 2) resident = -1;
    fclose(f);
    return resident < 0 ? -1 : resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static double seconds_since(const struct timespec *start) {
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - start->tv_sec) + 1e-9 * (double)(now.tv_nsec - start->tv_nsec);
}

int main(int argc, char **argv) {
    long rounds, iterations, r, total_runs = 0, total_mismatches = 0;
    struct timespec start;
    size_t k;
    int t;
    if (argc < 3 || argc - 3 >= MAX_INPUTS || (rounds = atol(argv[1])) < 1 || (iterations = atol(argv[2])) < 1) {
        fprintf(stderr, "usage: %s ROUNDS ITERATIONS [SCENARIO...] (at most %d)\n", argv[0], MAX_INPUTS - 1);
        return 2;
    }
    /* glibc raises its mmap and trim thresholds to the largest block freed
     * so far, and each of the 8 threads' arenas then keeps up to twice that
     * resident: resident memory rose by 11 MiB over 6 rounds before it
     * levelled off, measuring glibc's retention rather than what is still
     * allocated. Setting the threshold (to its default) turns that off.
     * AddressSanitizer's allocator ignores it and answers 0. */
    printf("mmap_threshold_fixed=%d\n", mallopt(M_MMAP_THRESHOLD, 128 * 1024));
    /* Where transparent huge pages are always on, an arena's resident size
     * moves in 2 MiB steps; off for this process, it moves by 4 KiB pages. */
    printf("thp_disabled=%d\n", prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0) == 0);
    leak = getenv("VP4D_SOAK_LEAK") != NULL && strcmp(getenv("VP4D_SOAK_LEAK"), "1") == 0;
    for (t = 3; t < argc; t++) {
        inputs[input_count].path = argv[t];
        inputs[input_count++].name = argv[t];
    }
    inputs[input_count].path = NULL;
    inputs[input_count++].name = "built";
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (k = 0; k < input_count; k++) {
        const result *ref = &references[k];
        if (run_input(&inputs[k], &references[k]) != 0) return 1;
        printf("reference %zu %s steps=%" PRIu64 " drones=%" PRIu64 " reward=%016" PRIx64 " rewards=%016" PRIx64
               " poses=%016" PRIx64 " pixels=%016" PRIx64 " records=%" PRIu64 " json=%" PRIu64 "\n",
               k, inputs[k].name, ref->steps, ref->drones, ref->reward_bits, ref->rewards_hash, ref->poses_hash,
               ref->pixels_hash, ref->records, ref->json_written);
    }
    for (r = 0; r < rounds; r++) {
        job jobs[THREADS];
        pthread_t threads[THREADS];
        struct timespec round_start;
        long before = resident_kib(), heap_before = heap_kib(), after, heap_after, runs = 0, mismatches = 0;
        clock_gettime(CLOCK_MONOTONIC, &round_start);
        for (t = 0; t < THREADS; t++) {
            jobs[t].thread = t;
            jobs[t].iterations = iterations;
            jobs[t].runs = jobs[t].mismatches = 0;
            if (pthread_create(&threads[t], NULL, soak_thread, &jobs[t]) != 0) {
                fprintf(stderr, "cannot start thread %d\n", t);
                return 1;
            }
        }
        for (t = 0; t < THREADS; t++) {
            pthread_join(threads[t], NULL);
            runs += jobs[t].runs;
            mismatches += jobs[t].mismatches;
        }
        after = resident_kib();
        heap_after = heap_kib();
        printf("round %ld runs=%ld rss_before_kib=%ld rss_after_kib=%ld heap_before_kib=%ld heap_after_kib=%ld "
               "mismatches=%ld seconds=%.3f\n",
               r, runs, before, after, heap_before, heap_after, mismatches, seconds_since(&round_start));
        fflush(stdout);
        total_runs += runs;
        total_mismatches += mismatches;
    }
    printf("soak threads=%d rounds=%ld iterations=%ld runs=%ld seconds=%.3f\n", THREADS, rounds, iterations,
           total_runs, seconds_since(&start));
    if (total_mismatches != 0) {
        fprintf(stderr, "%ld runs differed from their serial run\n", total_mismatches);
        return 1;
    }
    printf("soak passed\n");
    return 0;
}
