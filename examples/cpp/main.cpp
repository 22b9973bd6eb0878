// Plans a scenario through the C++ wrapper and prints each drone's path.
#include <cstdio>
#include <exception>

#include "vp4d.hpp"

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SCENARIO\n", argv[0]);
        return 2;
    }
    try {
        const vp4d::World world = vp4d::World::load(argv[1]);
        const vp4d::Plan plan = vp4d::Plan::run(world);
        const vp4d_plan_summary s = plan.summary();
        for (uint32_t d = 0; d < s.drones; ++d) {
            const auto path = plan.trajectory(d);
            std::printf("drone %u: (%.2f, %.2f) -> (%.2f, %.2f)\n", d, path.front().x, path.front().y, path.back().x,
                        path.back().y);
        }
        std::printf("mean view reward per drone: %.1f\n", s.mean_view_reward_per_drone);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
