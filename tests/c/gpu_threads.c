/* GPU coverage engines used from 4 threads at once through the C ABI, as
 * a DCC tool or a game engine would: run by tests/gpu.rs (on wgpu's GL
 * backend there, whose one context every call must share). Each thread,
 * in each round and at each render scale (1 and 0.3), makes its own
 * VP4D_BACKEND_GPU engine, queries single views and a 48-view batch, and
 * frees the engine while the other threads go on; every result must equal
 * a CPU engine's (made first, on the main thread) within the GPU's
 * documented tolerance: per face |gpu - cpu| <= 2 + sqrt(max) / 4 render
 * pixels (tests/gpu.rs's bound), and over all calls at most 1e-3 of the
 * pixels. Built with cc -std=c99 -Wall -Wextra -Wpedantic -Werror.
 *
 * Usage: gpu_threads SCENARIO
 * Prints
 *   backend <name>                  (what a GPU engine renders with)
 *   thread K round R scale S: singles=N batch=N failed=F panics=P
 *     seconds=A+B                  (the singles' time, the batch's)
 *   gpu threads: threads=4 calls=N failed=F panics=P faces_over_bound=B
 *     diff_px=D total_px=T equal_views=E views=V seconds=S
 *   all GPU thread checks passed     (only when nothing failed)
 * Exit status: 0 when all passed, 1 when a check failed, 3 when no GPU
 * engine can be made here (UNSUPPORTED; the message on stderr). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vp4d.h"

#ifndef THREADS
#define THREADS 4
#endif
#define ROUNDS 1
#define BATCH 48
#define SINGLES 4
#define SCALES 2

static const double scales[SCALES] = {1.0, 0.3};

static vp4d_world *world;
static uint32_t faces;
static uint32_t cam_w, cam_h;
static vp4d_pose poses[BATCH];
static uint32_t steps[BATCH];

/* A face's pixels: `key` is the global face for a batch's rows, and
 * actor << 16 | face for a single query's records. */
typedef struct {
    uint32_t key;
    double pixels;
} entry;

#define MAX_RECORDS 256

/* The CPU engine's answers, per scale: the batch (BATCH x faces
 * full-resolution pixels) and each pose's single query. */
static double *cpu_batch[SCALES];
static entry cpu_single[SCALES][BATCH][MAX_RECORDS];
static size_t cpu_single_len[SCALES][BATCH];

typedef struct {
    int k;
    unsigned calls, failed, panics, over_bound, equal_views, views;
    double diff_px, total_px;
} job;

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Full-resolution pixels per render pixel at `scale` (src/coverage/camera.rs). */
static double pixel_weight(double scale) {
    double w = floor(cam_w * scale + 0.5), h = floor(cam_h * scale + 0.5);
    if (w < 1) w = 1;
    if (h < 1) h = 1;
    return ((double)cam_w * cam_h) / (w * h);
}

static vp4d_status new_engine(uint32_t backend, double scale, vp4d_coverage **out) {
    vp4d_coverage_desc desc;
    vp4d_status s;
    desc.struct_size = sizeof desc; /* the init fills up to the caller's size */
    s = vp4d_coverage_desc_init(&desc);
    if (s != VP4D_STATUS_OK) return s;
    desc.backend = backend;
    desc.render_scale = scale;
    return vp4d_coverage_new(world, &desc, out);
}

/* A single query's records, as entries; its status. */
static vp4d_status single(const vp4d_coverage *e, uint32_t i, entry *out, size_t *n) {
    vp4d_face_coverage recs[MAX_RECORDS];
    size_t len = 0;
    vp4d_status s = vp4d_coverage_query(e, 0, steps[i], &poses[i], recs, MAX_RECORDS, &len);
    if (s != VP4D_STATUS_OK) return s;
    for (size_t r = 0; r < len; r++) {
        out[r].key = recs[r].actor << 16 | recs[r].face;
        out[r].pixels = recs[r].pixels;
    }
    *n = len;
    return s;
}

/* One face's comparison, in render pixels. */
static double compare_face(job *j, uint32_t key, double cpu, double gpu, double weight) {
    double a = cpu / weight, b = gpu / weight, d = fabs(a - b);
    double bound = 2 + floor(sqrt(a > b ? a : b) / 4);
    if (d > bound + 1e-6) {
        j->over_bound++;
        fprintf(stderr, "thread %d: face key %u: cpu %.2f gpu %.2f render px\n", j->k, key, a, b);
    }
    j->total_px += a;
    return d;
}

/* Compares one view (entries in key order) with the CPU's. */
static void compare(job *j, const entry *cpu, size_t nc, const entry *gpu, size_t ng, double weight) {
    double diff = 0;
    size_t p = 0, q = 0;
    while (p < nc || q < ng) {
        if (q == ng || (p < nc && cpu[p].key < gpu[q].key)) {
            diff += compare_face(j, cpu[p].key, cpu[p].pixels, 0, weight);
            p++;
        } else if (p == nc || gpu[q].key < cpu[p].key) {
            diff += compare_face(j, gpu[q].key, 0, gpu[q].pixels, weight);
            q++;
        } else {
            diff += compare_face(j, cpu[p].key, cpu[p].pixels, gpu[q].pixels, weight);
            p++;
            q++;
        }
    }
    j->diff_px += diff;
    j->views++;
    j->equal_views += diff == 0;
}

/* A batch row as entries. */
static void row_entries(const double *row, entry *out) {
    for (uint32_t g = 0; g < faces; g++) {
        out[g].key = g;
        out[g].pixels = row[g];
    }
}

static void failed(job *j, const char *what, vp4d_status s) {
    j->failed++;
    if (s == VP4D_STATUS_PANIC) j->panics++;
    fprintf(stderr, "thread %d: %s: %s: %s\n", j->k, what, vp4d_status_str(s), vp4d_last_error_message());
}

static void *run(void *arg) {
    job *j = arg;
    entry recs[MAX_RECORDS];
    entry *a = malloc(faces * sizeof(entry));
    entry *b = malloc(faces * sizeof(entry));
    double *batch = malloc((size_t)BATCH * faces * sizeof(double));
    for (int r = 0; r < ROUNDS; r++) {
        for (int si = 0; si < SCALES; si++) {
            /* Threads start at different scales, so that engines of both
             * scales are made, used and freed at once. */
            int s = (si + j->k) % SCALES;
            unsigned failed_before = j->failed, singles = 0, batches = 0;
            double t0 = now(), t_singles = 0;
            double w = pixel_weight(scales[s]);
            vp4d_coverage *e = NULL;
            vp4d_status st = new_engine(VP4D_BACKEND_GPU, scales[s], &e);
            j->calls++;
            if (st != VP4D_STATUS_OK) {
                failed(j, "vp4d_coverage_new", st);
                continue;
            }
            for (int q = 0; q < SINGLES; q++) {
                uint32_t i = (uint32_t)(j->k * 11 + r * 5 + q * 13) % BATCH;
                size_t n = 0;
                j->calls++;
                st = single(e, i, recs, &n);
                if (st != VP4D_STATUS_OK) {
                    failed(j, "vp4d_coverage_query", st);
                    continue;
                }
                compare(j, cpu_single[s][i], cpu_single_len[s][i], recs, n, w);
                singles++;
            }
            t_singles = now() - t0;
            size_t len = 0;
            j->calls++;
            st = vp4d_coverage_query_batch(e, 0, poses, steps, BATCH, batch, (size_t)BATCH * faces, &len);
            if (st != VP4D_STATUS_OK) {
                failed(j, "vp4d_coverage_query_batch", st);
            } else {
                for (int i = 0; i < BATCH; i++) {
                    row_entries(cpu_batch[s] + (size_t)i * faces, a);
                    row_entries(batch + (size_t)i * faces, b);
                    compare(j, a, faces, b, faces, w);
                }
                batches++;
            }
            vp4d_coverage_free(e);
            printf("thread %d round %d scale %.1f: singles=%u batch=%u failed=%u panics=%u seconds=%.1f+%.1f\n", j->k,
                   r, scales[s], singles, batches, j->failed - failed_before, j->panics, t_singles,
                   now() - t0 - t_singles);
            fflush(stdout);
        }
    }
    free(a);
    free(b);
    free(batch);
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: gpu_threads SCENARIO\n");
        return 2;
    }
    if (vp4d_world_load(argv[1], &world) != VP4D_STATUS_OK) {
        fprintf(stderr, "loading %s: %s\n", argv[1], vp4d_last_error_message());
        return 1;
    }
    vp4d_world_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    vp4d_drone_desc drone;
    memset(&drone, 0, sizeof drone);
    drone.struct_size = sizeof drone;
    if (vp4d_world_get_info(world, &info) != VP4D_STATUS_OK || vp4d_world_get_drone(world, 0, &drone) != VP4D_STATUS_OK) {
        fprintf(stderr, "world info: %s\n", vp4d_last_error_message());
        return 1;
    }
    faces = info.faces;
    cam_w = drone.camera.width;
    cam_h = drone.camera.height;
    /* Poses: the first drone's start, turned through 48 headings and moved
     * a little, at steps spread over the horizon. */
    for (int i = 0; i < BATCH; i++) {
        poses[i] = drone.start;
        poses[i].yaw = drone.start.yaw + 2 * 3.14159265358979 * i / BATCH;
        poses[i].x += 0.25 * (i % 3);
        poses[i].y -= 0.25 * (i % 4);
        steps[i] = (uint32_t)(i % info.steps);
    }
    vp4d_coverage *gpu = NULL;
    vp4d_status st = new_engine(VP4D_BACKEND_GPU, 1.0, &gpu);
    if (st == VP4D_STATUS_UNSUPPORTED) {
        fprintf(stderr, "no GPU engine here: %s\n", vp4d_last_error_message());
        return 3;
    }
    if (st != VP4D_STATUS_OK) {
        fprintf(stderr, "GPU engine: %s: %s\n", vp4d_status_str(st), vp4d_last_error_message());
        return 1;
    }
    char name[256];
    size_t name_len = 0;
    if (vp4d_coverage_get_backend_name(gpu, name, sizeof name, &name_len) != VP4D_STATUS_OK) return 1;
    printf("backend %s\n", name);
    fflush(stdout);
    vp4d_coverage_free(gpu);

    double t_cpu = now();
    for (int s = 0; s < SCALES; s++) {
        vp4d_coverage *cpu = NULL;
        if (new_engine(VP4D_BACKEND_CPU, scales[s], &cpu) != VP4D_STATUS_OK) {
            fprintf(stderr, "CPU engine: %s\n", vp4d_last_error_message());
            return 1;
        }
        cpu_batch[s] = malloc((size_t)BATCH * faces * sizeof(double));
        size_t len = 0;
        if (vp4d_coverage_query_batch(cpu, 0, poses, steps, BATCH, cpu_batch[s], (size_t)BATCH * faces, &len) !=
            VP4D_STATUS_OK) {
            fprintf(stderr, "CPU batch: %s\n", vp4d_last_error_message());
            return 1;
        }
        for (uint32_t i = 0; i < BATCH; i++) {
            if (single(cpu, i, cpu_single[s][i], &cpu_single_len[s][i]) != VP4D_STATUS_OK) {
                fprintf(stderr, "CPU query: %s\n", vp4d_last_error_message());
                return 1;
            }
        }
        vp4d_coverage_free(cpu);
    }

    printf("cpu reference: seconds=%.1f\n", now() - t_cpu);
    fflush(stdout);
    double t0 = now();
    pthread_t threads[THREADS];
    job jobs[THREADS];
    memset(jobs, 0, sizeof jobs);
    for (int k = 0; k < THREADS; k++) {
        jobs[k].k = k;
        if (pthread_create(&threads[k], NULL, run, &jobs[k]) != 0) {
            fprintf(stderr, "pthread_create failed\n");
            return 1;
        }
    }
    job all;
    memset(&all, 0, sizeof all);
    for (int k = 0; k < THREADS; k++) {
        pthread_join(threads[k], NULL);
        all.calls += jobs[k].calls;
        all.failed += jobs[k].failed;
        all.panics += jobs[k].panics;
        all.over_bound += jobs[k].over_bound;
        all.equal_views += jobs[k].equal_views;
        all.views += jobs[k].views;
        all.diff_px += jobs[k].diff_px;
        all.total_px += jobs[k].total_px;
    }
    printf("gpu threads: threads=%d calls=%u failed=%u panics=%u faces_over_bound=%u diff_px=%.0f total_px=%.0f "
           "equal_views=%u views=%u seconds=%.1f\n",
           THREADS, all.calls, all.failed, all.panics, all.over_bound, all.diff_px, all.total_px, all.equal_views,
           all.views, now() - t0);
    int ok = all.failed == 0 && all.over_bound == 0 && all.diff_px <= 1e-3 * all.total_px && all.total_px > 0 &&
             all.views == (unsigned)(THREADS * ROUNDS * SCALES * (SINGLES + BATCH));
    for (int s = 0; s < SCALES; s++) free(cpu_batch[s]);
    vp4d_world_free(world);
    if (!ok) {
        printf("GPU thread checks FAILED\n");
        return 1;
    }
    printf("all GPU thread checks passed\n");
    return 0;
}
