// The C ABI of include/vp4d.h, declared for P/Invoke. Every struct mirrors
// its C typedef field for field (same order, same widths: size_t is UIntPtr,
// pointers are IntPtr, a nested struct such as vp4d_camera is its own
// struct), so each is blittable and marshals without copying;
// tests/csharp.rs compares Marshal.SizeOf and every field offset with a C
// program compiled against the header, and every declaration here with the
// header's prototype. Nothing outside this assembly sees these names: the
// public API (World, Coverage, Planner, ...) converts and checks.
using System;
using System.Runtime.InteropServices;

namespace Vp4d
{
    internal static class Native
    {
        // "vp4d" resolves to libvp4d.so (Linux, Android), libvp4d.dylib
        // (macOS) and vp4d.dll (Windows); see the README for where Unity
        // looks. iOS links native code statically into the player, where
        // P/Invoke must name "__Internal".
#if UNITY_IOS && !UNITY_EDITOR
        internal const string Lib = "__Internal";
#else
        internal const string Lib = "vp4d";
#endif

        [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
        internal delegate int vp4d_progress_fn(IntPtr user, double fraction);

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_image_model_info
        {
            public uint struct_size, source, images, cameras;
            public ulong points;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_cluster_desc
        {
            public uint struct_size, method, size, clusters;
            public ulong seed;
            public uint has_ground, reserved;
            public double ground0, ground1, ground2, ground3; // double ground[4]
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_grouping_info
        {
            public uint struct_size, method, groups, has_medoids, has_shared_points, has_footprint_overlap, has_ground,
                images_in_no_group, images_in_several_groups, reserved;
            public double mean_shared_points, mean_view_angle_deg, mean_footprint_overlap;
            public double ground0, ground1, ground2, ground3; // double ground[4]
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_coverage_desc
        {
            public uint struct_size, backend, threads, reserved;
            public double render_scale;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_pose
        {
            public double x, y, z, yaw;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_face_coverage
        {
            public uint actor, face;
            public double pixels, ppa;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_plan_desc
        {
            public uint struct_size, planner, iterations, threads, has_stationary_bonus, backend;
            public double stationary_bonus, render_scale;
            public IntPtr progress; // vp4d_progress_fn
            public IntPtr user;
            public double time_budget_seconds, focal_weight;
            public uint coordinated_nodes, motion;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_plan_summary
        {
            public uint struct_size, drones, steps, collisions;
            public double mean_view_reward, mean_view_reward_per_drone, wall_seconds;
            public uint conflict_events, coordinated_nodes_expanded, coordinated_budget_exhausted,
                coordinated_from_incumbent;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_camera
        {
            public uint width, height;
            public double focal_px, cx, cy;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_trajectory_desc
        {
            public uint struct_size, drone, has_safety_radius, reserved;
            public vp4d_camera camera;
            public double safety_radius;
            public IntPtr poses; // const vp4d_pose*
            public UIntPtr poses_len;
            public IntPtr pitch; // const double*
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_replanner_desc
        {
            public uint struct_size, horizon, planner, backend, threads, predictor;
            public double budget_ms, render_scale, reuse_tolerance, keep_out_sigmas;
            public uint safety_filter, reserved;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_pose2
        {
            public double x, y, yaw;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_vec2
        {
            public double x, y;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_command
        {
            public uint struct_size, drone;
            public double time, x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_replanner_info
        {
            public uint struct_size, has_plan, in_progress, drones, horizon, budget_exhausted, shifted_drones,
                myopic_drones;
            public double time, step_seconds, wall_seconds;
            public ulong views_rendered, views_reused;
            public double view_reward;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_simulate_desc
        {
            public uint struct_size, mode, predictor, horizon, safety_filter, reserved;
            public ulong seed;
            public double deviation, budget_ms, keep_out_sigmas, keep_out_cap;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_simulation_info
        {
            public uint struct_size, mode, predictor, drones, steps, ticks, collisions, conflict_events,
                actor_safety_violations, actor_safety_violations_at_steps, drone_separation_violations,
                budget_exhausted_ticks, failed_ticks, safety_filtered_segments, fallback_plans, has_planned;
            public ulong seed;
            public double deviation, realized_mean_view_reward, realized_mean_view_reward_per_drone,
                planned_mean_view_reward, tick_ms_p50, tick_ms_p99, tick_ms_max;
            public ulong views_rendered;
            public double wall_seconds;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_smooth_desc
        {
            public uint struct_size, allow_violations, catch_up, reserved;
            public double max_speed, max_acceleration, max_yaw_rate, check_interval, sample_rate;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_export_desc
        {
            public uint struct_size, format, altitude, with_scene, binary, drone, use_geo, reserved;
            public double rate, geo_latitude, geo_longitude, geo_altitude, geo_heading;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_smooth_info
        {
            public uint struct_size, drones, segments, retimed_segments, fallback_segments, clear;
            public ulong violations;
            public double duration, plan_duration, max_lag, wall_seconds, sample_rate;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_sample
        {
            public double t, x, y, z, yaw, pitch, vx, vy, vz, ax, ay, az, yaw_rate;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_violation
        {
            public uint struct_size, drone, kind, other;
            public double time, distance, required, x, y, z;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_world_info
        {
            public uint struct_size, actors, faces, drones, steps, map_nx, map_ny, set_triangles;
            public double cell_size, step_seconds;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_actor_desc
        {
            public uint struct_size, shape, sides, box_faces;
            public double length, width, radius, height, safety_radius;
            public IntPtr poses; // const vp4d_pose2*
            public UIntPtr steps;
            public IntPtr name; // const char*
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_drone_desc
        {
            public uint struct_size, reserved;
            public vp4d_pose start;
            public vp4d_camera camera;
            public double tilt, max_speed, max_yaw_rate, max_acceleration, safety_radius, max_yaw_acceleration;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_world_builder_desc
        {
            public uint struct_size, map_nx, map_ny, steps;
            public IntPtr heights; // const double*
            public double cell_size, origin_x, origin_y, step_seconds;
        }

        [StructLayout(LayoutKind.Sequential)]
        internal struct vp4d_mesh_actor_desc
        {
            public uint struct_size, reserved;
            public IntPtr vertices; // const double*
            public UIntPtr vertex_count;
            public IntPtr indices; // const uint32_t*
            public UIntPtr triangle_count;
            public IntPtr face_ids; // const uint32_t*
            public IntPtr poses; // const vp4d_pose2*
            public IntPtr placements; // const double*
            public UIntPtr steps;
            public double safety_radius;
            public IntPtr name; // const char*
            public IntPtr frames; // const double*: a deforming mesh's vertices per step (0.5.0)
            public IntPtr face_names; // const char* const*
            public UIntPtr face_count;
        }

        // Image models and clustering (chapter 2).
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_image_model_load(byte[] path, out ImageModelHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_image_model_get_info(ImageModelHandle model, ref vp4d_image_model_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_image_model_free(IntPtr model);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_cluster_desc_init(ref vp4d_cluster_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_cluster_run(ImageModelHandle model, ref vp4d_cluster_desc desc, out GroupingHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_grouping_get_info(GroupingHandle grouping, ref vp4d_grouping_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_grouping_get_group(GroupingHandle grouping, uint index, [Out] uint[] ids, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_grouping_get_medoids(GroupingHandle grouping, [Out] uint[] ids, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_grouping_free(IntPtr grouping);

        // Coverage.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_coverage_desc_init(ref vp4d_coverage_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_coverage_new(WorldHandle world, ref vp4d_coverage_desc desc, out CoverageHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_coverage_get_backend_name(CoverageHandle engine, [Out] byte[] buf, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_coverage_free(IntPtr engine);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_coverage_query(CoverageHandle engine, uint drone, uint t, ref vp4d_pose pose, [Out] vp4d_face_coverage[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_coverage_query_batch(CoverageHandle engine, uint drone, [In] vp4d_pose[] poses, [In] uint[] steps, UIntPtr n, [Out] double[] pixels, UIntPtr cap, out UIntPtr len);

        // Planning.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_desc_init(ref vp4d_plan_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_run(WorldHandle world, ref vp4d_plan_desc desc, out PlanHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_plan_free(IntPtr plan);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_get_trajectory(PlanHandle plan, uint drone, [Out] vp4d_pose[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_get_trajectory_pitch(PlanHandle plan, uint drone, [Out] double[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_get_view_rewards(PlanHandle plan, [Out] double[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_get_summary(PlanHandle plan, ref vp4d_plan_summary summary);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_to_json(PlanHandle plan, [Out] byte[] buf, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_evaluate(WorldHandle world, [In] vp4d_pose[] poses, UIntPtr count, [Out] double[] rewards, UIntPtr rewards_cap, ref vp4d_plan_summary summary);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_trajectory_desc_init(ref vp4d_trajectory_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_evaluate_trajectories(WorldHandle world, [In] vp4d_trajectory_desc[] trajectories, UIntPtr count, [Out] double[] rewards, UIntPtr rewards_cap, ref vp4d_plan_summary summary);

        // Receding-horizon replanning.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_desc_init(ref vp4d_replanner_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_new(WorldHandle world, ref vp4d_replanner_desc desc, out ReplannerHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_observe(ReplannerHandle replanner, double time, [In] vp4d_pose[] drones, UIntPtr drone_count, [In] vp4d_pose2[] actors, UIntPtr actor_count);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_observe_with_velocities(ReplannerHandle replanner, double time, [In] vp4d_pose[] drones, UIntPtr drone_count, [In] vp4d_vec2[] velocities, UIntPtr velocity_count, [In] vp4d_pose2[] actors, UIntPtr actor_count);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_step(ReplannerHandle replanner, uint max_work, out uint done);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_tick(ReplannerHandle replanner, double budget_ms);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_get_plan(ReplannerHandle replanner, uint drone, [Out] vp4d_pose[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_get_command(ReplannerHandle replanner, uint drone, double tau, ref vp4d_command @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_replanner_get_info(ReplannerHandle replanner, ref vp4d_replanner_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_replanner_free(IntPtr replanner);

        // Simulation.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_simulate_desc_init(ref vp4d_simulate_desc desc);
        // plan: null (NULL) or one desc.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_simulate(WorldHandle world, ref vp4d_simulate_desc desc, [In] vp4d_plan_desc[] plan, out SimulationHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_simulation_free(IntPtr simulation);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_simulation_get_info(SimulationHandle simulation, ref vp4d_simulation_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_simulation_get_view_rewards(SimulationHandle simulation, [Out] double[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_simulation_to_json(SimulationHandle simulation, [Out] byte[] buf, UIntPtr cap, out UIntPtr len);

        // Smoothing.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_desc_init(ref vp4d_smooth_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_plan_smooth(WorldHandle world, PlanHandle plan, ref vp4d_smooth_desc desc, out SmoothHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_get_info(SmoothHandle smooth, ref vp4d_smooth_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_get_samples(SmoothHandle smooth, uint drone, [Out] vp4d_sample[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_get_knot_times(SmoothHandle smooth, [Out] double[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_get_violation(SmoothHandle smooth, ulong index, ref vp4d_violation violation);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_export_desc_init(ref vp4d_export_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_smooth_export(WorldHandle world, SmoothHandle smooth, ref vp4d_export_desc desc, [Out] byte[] @out, UIntPtr cap, out UIntPtr len);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_smooth_free(IntPtr smooth);

        // Library, errors.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern uint vp4d_abi_version();
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_set_memory_budget(ulong bytes);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern ulong vp4d_get_memory_budget();
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern IntPtr vp4d_version_string();
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern IntPtr vp4d_status_str(int status);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern IntPtr vp4d_last_error_message();
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_last_error_copy([Out] byte[] buf, UIntPtr cap, out UIntPtr len);

        // Worlds.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_load(byte[] path, out WorldHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_start_configurations(WorldHandle world, byte[] starts_csv, out uint count);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_with_starts(WorldHandle world, byte[] starts_csv, uint k, out WorldHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_load_from_memory(byte[] text, UIntPtr len, uint format, out WorldHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_world_free(IntPtr world);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_get_info(WorldHandle world, ref vp4d_world_info info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_get_drone(WorldHandle world, uint drone, ref vp4d_drone_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_desc_init(ref vp4d_world_builder_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_new(ref vp4d_world_builder_desc desc, out WorldBuilderHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_actor_desc_init(ref vp4d_actor_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_add_actor(WorldBuilderHandle builder, ref vp4d_actor_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_drone_desc_init(ref vp4d_drone_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_add_drone(WorldBuilderHandle builder, ref vp4d_drone_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_add_mesh(WorldBuilderHandle builder, byte[] name, [In] double[] vertices, UIntPtr vertex_count, [In] uint[] indices, UIntPtr triangle_count);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_mesh_actor_desc_init(ref vp4d_mesh_actor_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_add_mesh_actor(WorldBuilderHandle builder, ref vp4d_mesh_actor_desc desc);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern int vp4d_world_builder_build(WorldBuilderHandle builder, out WorldHandle @out);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        internal static extern void vp4d_world_builder_free(IntPtr builder);
    }
}
