/* plan: load a scenario, plan it with the defaults, print the trajectories.
 *
 *   cc -std=c99 -I include examples/c/plan.c target/release/libvp4d.a \
 *      -lpthread -ldl -lm -o plan
 *   ./plan SCENARIO.yaml
 *
 * Prints one line per drone and step ("drone D t x y z yaw") and the mean
 * view reward per drone. On failure prints the status name and vp4d's
 * message to stderr and exits 1. */
#include <stdio.h>
#include <stdlib.h>

#include "vp4d.h"

/* Reports a failed call; the message is read before any other vp4d call. */
static int fail(const char *what, vp4d_status status) {
    const char *message = vp4d_last_error_message();
    fprintf(stderr, "plan: %s: %s: %s\n", what, vp4d_status_str(status), message);
    return 1;
}

int main(int argc, char **argv) {
    vp4d_world *world = NULL;
    vp4d_plan *plan = NULL;
    vp4d_pose *poses = NULL;
    vp4d_plan_summary summary;
    vp4d_status status;
    uint32_t d;
    int rc = 1;

    if (argc != 2) {
        fprintf(stderr, "usage: %s SCENARIO\n", argc > 0 ? argv[0] : "plan");
        return 2;
    }
    status = vp4d_world_load(argv[1], &world);
    if (status != VP4D_STATUS_OK) {
        rc = fail("vp4d_world_load", status);
        goto done;
    }
    status = vp4d_plan_run(world, NULL, &plan);
    if (status != VP4D_STATUS_OK) {
        rc = fail("vp4d_plan_run", status);
        goto done;
    }
    summary.struct_size = sizeof summary;
    status = vp4d_plan_get_summary(plan, &summary);
    if (status != VP4D_STATUS_OK) {
        rc = fail("vp4d_plan_get_summary", status);
        goto done;
    }
    poses = malloc((summary.steps > 0 ? summary.steps : 1) * sizeof *poses);
    if (poses == NULL) {
        fprintf(stderr, "plan: out of memory\n");
        goto done;
    }
    for (d = 0; d < summary.drones; d++) {
        size_t len = 0, t;
        status = vp4d_plan_get_trajectory(plan, d, poses, summary.steps, &len);
        if (status != VP4D_STATUS_OK) {
            rc = fail("vp4d_plan_get_trajectory", status);
            goto done;
        }
        printf("drone %u\n", (unsigned)d);
        for (t = 0; t < len; t++) {
            printf("%u %.6f %.6f %.6f %.6f\n", (unsigned)t, poses[t].x, poses[t].y, poses[t].z, poses[t].yaw);
        }
    }
    printf("mean view reward per drone: %.6f (%u drones, %u steps, %u in collisions)\n",
           summary.mean_view_reward_per_drone, (unsigned)summary.drones, (unsigned)summary.steps,
           (unsigned)summary.collisions);
    rc = 0;

done:
    free(poses);
    vp4d_plan_free(plan);
    vp4d_world_free(world);
    return rc;
}
