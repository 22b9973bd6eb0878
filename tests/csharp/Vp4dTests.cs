// The C# binding's test program, run by tests/csharp.rs under Mono against
// the freshly built libvp4d.so. Each mode prints what the Rust test compares
// with the Rust API (doubles as their 64-bit patterns, so equal means
// bit-equal) and ends with "MODE passed"; any failed check exits 1 with a
// "FAIL" line.
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Reflection;
using System.Runtime.InteropServices;
using System.Threading;
using Vp4d;

static class Vp4dTests
{
    static int Main(string[] args)
    {
        try
        {
            switch (args[0])
            {
                case "layout": Layout(); break;
                case "corpus": Corpus(args[1], args.Skip(2).ToArray()); break;
                case "errors": Errors(args[1], args[2]); FromText(args[3]); break;
                case "builder": Builder(); break;
                case "replanner": Replan(args[1], args[2]); break;
                case "simulate": Simulate(args[1]); break;
                case "cluster": Cluster(args[1]); break;
                case "threads": Threads(args[1]); break;
                case "bench": Bench(args[1], int.Parse(args[2])); break;
                default: throw new ArgumentException("unknown mode " + args[0]);
            }
            Console.WriteLine(args[0] + " passed");
            return 0;
        }
        catch (Exception e)
        {
            Console.WriteLine("FAIL " + e);
            return 1;
        }
    }

    static string B(double v)
    {
        return BitConverter.DoubleToInt64Bits(v).ToString("x16");
    }

    static void Check(bool ok, string what)
    {
        if (!ok)
            throw new Exception("check failed: " + what);
    }

    // Every interop struct's size and field offsets, and every P/Invoke
    // declaration's signature, found by reflection so that nothing can be
    // left out of the comparison with the C compiler's view.
    static void Layout()
    {
        var native = typeof(World).Assembly.GetType("Vp4d.Native", true);
        foreach (var t in native.GetNestedTypes(BindingFlags.NonPublic | BindingFlags.Public).OrderBy(t => t.Name))
        {
            if (!t.IsValueType)
                continue;
            Console.WriteLine("size " + t.Name + " " + Marshal.SizeOf(t));
            foreach (var f in t.GetFields(BindingFlags.Public | BindingFlags.Instance))
                Console.WriteLine("offset " + t.Name + " " + f.Name + " " + Marshal.OffsetOf(t, f.Name).ToInt64());
        }
        foreach (var m in native.GetMethods(BindingFlags.NonPublic | BindingFlags.Static).OrderBy(m => m.Name))
        {
            var dll = (DllImportAttribute)m.GetCustomAttributes(typeof(DllImportAttribute), false).FirstOrDefault();
            if (dll == null)
                continue;
            var ps = m.GetParameters().Select(p => p.ParameterType.Name);
            Console.WriteLine("import " + dll.Value + " " + dll.CallingConvention + " " + (dll.EntryPoint ?? m.Name) + " " +
                              m.ReturnType.Name + " (" + string.Join(", ", ps) + ")");
        }
        foreach (var d in native.GetNestedTypes(BindingFlags.NonPublic).Where(t => t.IsSubclassOf(typeof(Delegate))))
        {
            var inv = d.GetMethod("Invoke");
            var conv = (UnmanagedFunctionPointerAttribute)d.GetCustomAttributes(typeof(UnmanagedFunctionPointerAttribute), false).First();
            Console.WriteLine("callback " + d.Name + " " + conv.CallingConvention + " " + inv.ReturnType.Name + " (" +
                              string.Join(", ", inv.GetParameters().Select(p => p.ParameterType.Name)) + ")");
        }
        Console.WriteLine("abi " + Library.AbiVersion + " " + Library.Version);
        UnityFrame();
    }

    // Pose.ToUnity against Unity's own rule, written out: Quaternion.Euler(x,
    // y, 0) turns forward (0, 0, 1) first about x (positive looks down), then
    // about y (positive turns right), in a left-handed frame with y up. The
    // camera's optical axis in vp4d is (cos p cos yaw, cos p sin yaw, -sin p).
    static void UnityFrame()
    {
        const double deg = Math.PI / 180.0;
        foreach (var yaw in new[] { 0.0, 0.3, Math.PI / 2, 2.5, -1.2, 7.069 })
        {
            foreach (var pitch in new[] { 0.0, 0.4, Math.PI / 2, -0.2 })
            {
                var u = new Pose(1.5, -2.0, 7.25, yaw, pitch).ToUnity();
                Check(u.X == 1.5 && u.Y == 7.25 && u.Z == -2.0 && u.EulerZ == 0, "Unity position (x, z, y)");
                double th = u.EulerX * deg, ph = u.EulerY * deg;
                var unityForward = new[] { Math.Cos(th) * Math.Sin(ph), -Math.Sin(th), Math.Cos(th) * Math.Cos(ph) };
                var axis = new[] { Math.Cos(pitch) * Math.Cos(yaw), Math.Cos(pitch) * Math.Sin(yaw), -Math.Sin(pitch) };
                var axisInUnity = new[] { axis[0], axis[2], axis[1] };
                for (int k = 0; k < 3; k++)
                    Check(Math.Abs(unityForward[k] - axisInUnity[k]) < 1e-12, "Unity forward = optical axis at yaw " + yaw + ", pitch " + pitch);
            }
        }
        Check(new Pose(0, 0, 0, 1.0).ToUnity().EulerX == 0, "a NaN pitch is level");
        var fov = new DroneDesc { Height = 1000, FocalPx = 500 }.VerticalFieldOfViewDeg;
        Check(Math.Abs(fov - 90.0) < 1e-12, "a 1000 px image at 500 px focal length is 90 degrees high, not " + fov);
        Console.WriteLine("unity frame checked");
    }

    static PlannerKind Kind(string name)
    {
        return (PlannerKind)Enum.Parse(typeof(PlannerKind), name);
    }

    // Plans with each planner, then queries the first plan's poses one by one
    // and as one batch.
    static void Corpus(string scenario, string[] planners)
    {
        using (var world = World.Load(scenario))
        {
            var info = world.Info;
            Console.WriteLine("info " + info.Drones + " " + info.Actors + " " + info.Horizon + " " + info.Faces);
            for (int d = 0; d < info.Drones; d++)
            {
                var dd = world.Drone(d);
                Console.WriteLine("drone " + d + " " + dd.Width + " " + dd.Height + " " + B(dd.FocalPx) + " " + B(dd.Cx.Value) + " " +
                                  B(dd.Cy.Value) + " " + B(dd.Tilt) + " " + B(dd.MaxSpeed) + " " + B(dd.MaxYawRate) + " " +
                                  B(dd.MaxAcceleration) + " " + B(dd.SafetyRadius) + " " + B(dd.Start.X) + " " + B(dd.Start.Y) + " " + B(dd.Start.Z) + " " + B(dd.Start.Yaw) + " " +
                                  B(dd.MaxYawAcceleration));
            }
            Pose[][] first = null;
            foreach (var name in planners)
            {
                var fractions = new List<double>();
                using (var plan = Planner.Plan(world, new PlanOptions
                       {
                           Planner = Kind(name),
                           Backend = Backend.Cpu,
                           Progress = f => { fractions.Add(f); return true; },
                       }))
                {
                    Check(fractions.Count > 0 && fractions.Last() <= 1.0, name + ": progress was reported");
                    for (int i = 1; i < fractions.Count; i++)
                        Check(fractions[i] >= fractions[i - 1], name + ": progress never goes back");
                    Console.WriteLine("plan " + name + " " + plan.DroneCount + " " + plan.Steps + " " + B(plan.MeanViewReward));
                    var rewards = plan.ViewRewards;
                    Check(rewards.Length == plan.Steps, name + ": one reward per step");
                    for (int t = 0; t < rewards.Length; t++)
                        Console.WriteLine("reward " + name + " " + t + " " + B(rewards[t]));
                    var all = new Pose[plan.DroneCount][];
                    for (int d = 0; d < plan.DroneCount; d++)
                    {
                        all[d] = plan.Trajectory(d);
                        for (int t = 0; t < all[d].Length; t++)
                        {
                            var q = all[d][t];
                            Console.WriteLine("pose " + name + " " + d + " " + t + " " + B(q.X) + " " + B(q.Y) + " " + B(q.Z) +
                                              " " + B(q.Yaw) + " " + B(q.Pitch));
                        }
                    }
                    var json = plan.ToJson();
                    Check(json.Contains("vp4d-plan/1"), name + ": the JSON names its schema");
                    Console.WriteLine("json " + name + " " + json.Length);
                    if (Kind(name) != PlannerKind.Formation)
                    {
                        // (A formation's drones are its own, not the world's.)
                        // Scoring the plan's own trajectories gives its rewards back.
                        var ev = Planner.Evaluate(world, all);
                        Check(ev.MeanViewReward == plan.MeanViewReward, name + ": Evaluate of the plan = its reward (" +
                              ev.MeanViewReward + " vs " + plan.MeanViewReward + ")");
                        var specs = all.Select((tr, d) => new TrajectorySpec { Drone = d, Poses = tr, UsePitch = true }).ToArray();
                        var ev2 = Planner.Evaluate(world, specs);
                        // Each drone's own camera given explicitly (vp4d_camera in the
                        // trajectory desc) films the same.
                        var own = all.Select((tr, d) =>
                        {
                            var dd = world.Drone(d);
                            return new TrajectorySpec
                            {
                                Drone = d, Poses = tr, UsePitch = true,
                                Camera = new CameraDesc
                                {
                                    Width = dd.Width, Height = dd.Height, Focal = dd.FocalPx, PrincipalX = dd.Cx.Value,
                                    PrincipalY = dd.Cy.Value, SafetyRadius = dd.SafetyRadius,
                                },
                            };
                        }).ToArray();
                        var ev3 = Planner.Evaluate(world, own);
                        Check(ev3.MeanViewReward == ev2.MeanViewReward, name + ": the drones' cameras given explicitly (" +
                              ev3.MeanViewReward + " vs " + ev2.MeanViewReward + ")");
                        Console.WriteLine("evaluate " + name + " " + B(ev.MeanViewReward) + " " + B(ev2.MeanViewReward));
                    }
                    if (first == null)
                    {
                        first = all;
                        PrintSmoothing(world, plan);
                    }
                }
            }
            // A GreedyPerspectives start configuration (vp4d_world_with_starts): the last one, planned coarsely.
            var startsCsv = Path.Combine(Path.GetDirectoryName(scenario), "starts.csv");
            if (File.Exists(startsCsv))
            {
                int n = world.StartConfigurations(startsCsv);
                using (var moved = world.WithStarts(startsCsv, n - 1))
                using (var plan = Planner.Plan(moved, new PlanOptions { Planner = PlannerKind.Sequential, Backend = Backend.Cpu, RenderScale = 0.05 }))
                    Console.WriteLine("starts " + n + " " + B(moved.Drone(0).Start.X) + " " + B(moved.Drone(0).Start.Yaw) + " " + B(plan.MeanViewReward));
                Expect(Status.OutOfRange, "k = " + n, () => world.WithStarts(startsCsv, n).Dispose());
                Expect(Status.Io, "nowhere.csv", () => world.StartConfigurations(startsCsv + ".nowhere.csv"));
            }
            // The motion model a host picks over the file's (vp4d_plan_desc.motion).
            foreach (var motion in new[] { MotionModel.Dynamic, MotionModel.Limits, MotionModel.OneCell })
            {
                using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.ViewSearch, Backend = Backend.Cpu, Motion = motion }))
                    Console.WriteLine("motion " + (int)motion + " " + plan.Steps + " " + B(plan.MeanViewReward));
            }
            using (var engine = new Coverage(world, new CoverageOptions { Backend = Backend.Cpu }))
            {
                Check(engine.BackendName == "cpu", "the CPU engine names itself cpu, not " + engine.BackendName);
                for (int d = 0; d < info.Drones; d++)
                {
                    for (int t = 0; t < info.Horizon; t += 4)
                    {
                        var faces = engine.Query(d, t, first[d][t]);
                        Console.WriteLine("query " + d + " " + t + " " + faces.Length);
                        foreach (var f in faces)
                            Console.WriteLine("face " + d + " " + t + " " + f.Actor + " " + f.Face + " " + B(f.Pixels) + " " + B(f.Ppa));
                    }
                }
                var steps = Enumerable.Range(0, info.Horizon).ToArray();
                var pixels = engine.QueryBatch(0, steps, first[0]);
                Check(pixels.Length == info.Horizon * engine.Faces, "batch length = views x faces");
                for (int i = 0; i < pixels.Length; i++)
                    if (pixels[i] != 0)
                        Console.WriteLine("batch " + i / engine.Faces + " " + i % engine.Faces + " " + B(pixels[i]));
                // One view's records equal its row of the batch.
                var one = engine.Query(0, 2, first[0][2]);
                Check(one.Length == pixels.Skip(2 * engine.Faces).Take(engine.Faces).Count(p => p > 0), "query = batch row");
            }
        }
    }

    // The first plan smoothed within 5 m/s, 4 m/s^2 and 3 rad/s.
    static void PrintSmoothing(World world, Plan plan)
    {
        using (var sm = plan.Smooth(world, new SmoothOptions { MaxSpeed = 5, MaxAcceleration = 4, MaxYawRate = 3 }))
        {
            var si = sm.Info;
            Console.WriteLine("smooth " + si.Drones + " " + B(si.Duration) + " " + (si.Clear ? 1 : 0));
            var knots = sm.KnotTimes;
            for (int k = 0; k < knots.Length; k++)
                Console.WriteLine("knot " + k + " " + B(knots[k]));
            for (int d = 0; d < si.Drones; d++)
            {
                var s = sm.Samples(d);
                Console.WriteLine("samples " + d + " " + s.Length + " " + B(s[s.Length / 2].X) + " " + B(s[s.Length / 2].Pitch) +
                                  " " + B(s[s.Length - 1].T));
            }
            // The hand-off formats: length and FNV-1a hash of each file, which the Rust side repeats.
            var geo = new GeoOrigin { Latitude = 47.3769, Longitude = 8.5417, Altitude = 408, Heading = 30 };
            var exports = new[]
            {
                new ExportOptions { Format = ExportFormat.Csv, Geo = geo, Altitude = AltitudeReference.Ground, Rate = 7.5 },
                new ExportOptions { Format = ExportFormat.Wpml, Geo = geo, Drone = 0 },
                new ExportOptions { Format = ExportFormat.Usd, WithScene = true },
                new ExportOptions { Format = ExportFormat.Gltf, WithScene = true, Binary = true },
                new ExportOptions { Format = ExportFormat.Litchi, Geo = geo, Drone = 0 },
                new ExportOptions { Format = ExportFormat.QgcPlan, Geo = geo, Drone = 1, Altitude = AltitudeReference.Ellipsoid },
            };
            foreach (var o in exports)
            {
                var bytes = sm.Export(world, o);
                Console.WriteLine("export " + (int)o.Format + " " + bytes.Length + " " + Fnv1a(bytes));
            }
            Expect(Status.InvalidArgument, "desc.altitude = ellipsoid",
                   () => sm.Export(world, new ExportOptions { Format = ExportFormat.Litchi, Geo = geo, Drone = 0, Altitude = AltitudeReference.Ellipsoid }));
            Expect(Status.InvalidArgument, "desc.drone = VP4D_EXPORT_ALL_DRONES",
                   () => sm.Export(world, new ExportOptions { Format = ExportFormat.Wpml, Geo = geo }));
            Expect(Status.InvalidArgument, "desc.use_geo = kml", () => sm.Export(world, new ExportOptions { Format = ExportFormat.Kml }));
        }
    }

    // FNV-1a, 64 bits: a file's fingerprint both sides compute.
    static string Fnv1a(byte[] bytes)
    {
        ulong h = 14695981039346656037UL;
        foreach (var b in bytes)
        {
            h ^= b;
            h *= 1099511628211UL;
        }
        return h.ToString("x16");
    }

    static void Expect(Status status, string fragment, Action call)
    {
        try
        {
            call();
        }
        catch (Vp4dException e)
        {
            Check(e.Status == status, "expected " + status + ", got " + e.Status + ": " + e.Message);
            Check(e.Message.Contains(fragment), "the message '" + e.Message + "' contains '" + fragment + "'");
            Check(e.StatusName == "VP4D_STATUS_" + ToCName(status), "StatusName " + e.StatusName);
            Console.WriteLine("error " + status + " " + e.Message.Replace('\n', ' '));
            return;
        }
        throw new Exception("expected " + status + " (" + fragment + "), got no exception");
    }

    static string ToCName(Status s)
    {
        var n = s.ToString();
        var o = "";
        for (int i = 0; i < n.Length; i++)
        {
            if (i > 0 && char.IsUpper(n[i]))
                o += "_";
            o += char.ToUpperInvariant(n[i]);
        }
        return o;
    }

    static void Expect<T>(string what, Action call) where T : Exception
    {
        try
        {
            call();
        }
        catch (T)
        {
            Console.WriteLine("managed " + typeof(T).Name + " " + what);
            return;
        }
        throw new Exception("expected " + typeof(T).Name + " for " + what);
    }

    static void Errors(string scenario, string dir)
    {
        Expect(Status.Io, "no-such-world.yaml", () => World.Load(Path.Combine(dir, "no-such-world.yaml")));
        var bad = Path.Combine(dir, "bad.yaml");
        File.WriteAllText(bad, "map: [1, 2\n");
        Expect(Status.Parse, "bad.yaml", () => World.Load(bad));
        Expect(Status.Parse, "", () => World.FromText("{\"map\": ", ScenarioFormat.Json));
        Expect<ArgumentNullException>("World.Load(null)", () => World.Load(null));
        using (var world = World.Load(scenario))
        {
            var info = world.Info;
            using (var engine = new Coverage(world, 0.0))
            {
                var pose = new Pose(15.5, 1.5, 5.0, Math.PI / 2);
                Expect(Status.OutOfRange, "drone = " + info.Drones, () => engine.Query(info.Drones, 0, pose));
                Expect(Status.OutOfRange, "t = " + info.Horizon, () => engine.Query(0, info.Horizon, pose));
                Expect(Status.OutOfRange, "drone = -1", () => engine.Query(-1, 0, pose));
                Expect(Status.OutOfRange, "drone = " + info.Drones, () => world.Drone(info.Drones));
                Expect(Status.InvalidArgument, "NaN", () => engine.Query(0, 0, new Pose(double.NaN, 1.5, 5.0, 0)));
                Expect(Status.InvalidArgument, "NaN", () => engine.QueryBatch(0, new[] { 0, 1 }, new[] { pose, new Pose(1, 1, double.NaN, 0) }));
                Expect(Status.OutOfRange, "steps[1]", () => engine.QueryBatch(0, new[] { 0, info.Horizon }, new[] { pose, pose }));
                Expect(Status.InvalidArgument, "steps", () => engine.QueryBatch(0, new int[0], new[] { pose }));
            }
            Expect(Status.InvalidArgument, "render_scale", () => new Coverage(world, double.NaN));
            Expect(Status.InvalidArgument, "render_scale", () => new Coverage(world, 2.0));
            Expect(Status.InvalidArgument, "desc.planner", () => Planner.Plan(world, new PlanOptions { Planner = (PlannerKind)99 }));
            Expect(Status.InvalidArgument, "stationary_bonus", () => Planner.Plan(world, new PlanOptions { StationaryBonus = double.NaN }));
            Expect(Status.InvalidArgument, "focal_weight", () => Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Coordinated, FocalWeight = 0.5 }));
            Expect(Status.Cancelled, "cancelled", () => Planner.Plan(world, new PlanOptions { Progress = f => false }));
            // An exception in the callback cancels the plan and comes back
            // out of Plan itself, not through native frames.
            Expect<InvalidTimeZoneException>("from the progress callback",
                () => Planner.Plan(world, new PlanOptions { Progress = f => { throw new InvalidTimeZoneException("from the callback"); } }));
            using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Sequential }))
            {
                Expect(Status.OutOfRange, "drone = " + plan.DroneCount, () => plan.Trajectory(plan.DroneCount));
                Expect(Status.InvalidArgument, "max_speed", () => plan.Smooth(world, new SmoothOptions { MaxSpeed = -1 }));
                var poses = Enumerable.Range(0, info.Drones).Select(d => plan.Trajectory(d)).ToArray();
                Expect(Status.InvalidArgument, "trajectories", () => Planner.Evaluate(world, poses.Take(1).ToArray()));
                poses[0][3].Y = double.NaN;
                Expect(Status.InvalidArgument, "NaN", () => Planner.Evaluate(world, poses));
                var spec = new TrajectorySpec { Drone = 0, Poses = plan.Trajectory(0), UsePitch = true };
                spec.Poses[1].Pitch = 3.0;
                Expect(Status.InvalidArgument, "pitch", () => Planner.Evaluate(world, new[] { spec }));
                spec.Poses[1].Pitch = 0.5;
                spec.Camera = new CameraDesc { Height = 120, Focal = 100 };
                Expect(Status.InvalidArgument, "Camera.Width", () => Planner.Evaluate(world, new[] { spec }));
                plan.Dispose();
                Check(plan.IsDisposed, "IsDisposed after Dispose");
                Expect<ObjectDisposedException>("Plan.Trajectory after Dispose", () => plan.Trajectory(0));
                plan.Dispose();
            }
            var old = Library.MemoryBudget;
            Expect(Status.InvalidArgument, "", () => Library.MemoryBudget = 1000);
            Check(Library.MemoryBudget == old, "a refused budget leaves the budget");
            Library.MemoryBudget = 1 << 20;
            try
            {
                Expect(Status.TooLarge, "over the memory budget", () => new Coverage(world, 1.0));
            }
            finally
            {
                Library.MemoryBudget = 0;
            }
            Check(Library.MemoryBudget == old, "0 restores the default budget");
            Check(Library.StatusName((Status)1234) == "VP4D_STATUS_UNKNOWN", "unknown status name");
            Check(Library.LastErrorMessage == "", "the last call succeeded");
        }
        Expect<ObjectDisposedException>("World.Info after Dispose", () => { var w = World.Load(scenario); w.Dispose(); var i = w.Info; });
    }

    // The same world from its file and from its text, in each format.
    static void FromText(string json)
    {
        using (var file = World.Load(json))
        using (var text = World.FromText(File.ReadAllText(json), ScenarioFormat.Json))
        using (var a = Planner.Plan(file, new PlanOptions { Backend = Backend.Cpu }))
        using (var b = Planner.Plan(text, new PlanOptions { Backend = Backend.Cpu }))
        {
            var fi = file.Info;
            var ti = text.Info;
            Check(fi.Drones == ti.Drones && fi.Actors == ti.Actors && fi.Faces == ti.Faces && fi.Horizon == ti.Horizon &&
                  fi.MapNx == ti.MapNx && fi.CellSize == ti.CellSize, "FromText = Load");
            Check(a.MeanViewReward == b.MeanViewReward, "the same plan from the file and the text");
            Console.WriteLine("fromtext " + B(b.MeanViewReward));
        }
        Expect(Status.Parse, "", () => World.FromText("", ScenarioFormat.Yaml));
    }

    // A world from engine data: a flat map, a box and a cylinder, a mesh
    // actor, a set mesh and two drones.
    static void Builder()
    {
        int nx = 20, ny = 12, horizon = 6;
        var heights = new double[nx * ny];
        for (int i = 8; i < 10; i++)
            for (int j = 0; j < 4; j++)
                heights[i * ny + j] = 3.0;
        Expect(Status.InvalidArgument, "heights", () => new WorldBuilder(heights, nx, ny + 1, 1.0, 0, 0, horizon, 1.0));
        Expect(Status.InvalidArgument, "desc.map_nx", () => new WorldBuilder(null, 0, ny, 1.0, 0, 0, horizon, 1.0));
        using (var b = new WorldBuilder(heights, nx, ny, 1.0, 0, 0, horizon, 1.0))
        {
            var walk = Enumerable.Range(0, horizon).Select(t => new Pose2(4 + 0.5 * t, 6, 0)).ToArray();
            b.AddActor(new ActorDesc { Shape = ActorShape.Box, Length = 1, Width = 0.6, Height = 1.8, Name = "walker" }, walk);
            var walk2 = Enumerable.Range(0, horizon).Select(t => new Pose2(14, 3 + 0.5 * t, Math.PI / 2)).ToArray();
            b.AddActor(new ActorDesc { Shape = ActorShape.Cylinder, Sides = 6, Radius = 0.4, Height = 1.7 }, walk2);
            var tet = new MeshActorDesc
            {
                Vertices = new double[] { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1 },
                Indices = new[] { 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3 },
                FaceIds = new[] { 0, 0, 1, 1 },
                Poses = Enumerable.Range(0, horizon).Select(t => new Pose2(10, 9, 0.1 * t)).ToArray(),
                Name = "tetra",
            };
            b.AddMeshActor(tet);
            tet.Indices = new[] { 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 9 };
            Expect(Status.InvalidArgument, "indices[11]", () => b.AddMeshActor(tet));
            Expect(Status.OutOfRange, "desc.Indices[0]", () => { tet.Indices = new[] { -1, 0, 0 }; b.AddMeshActor(tet); });
            b.AddMesh("wall", new double[] { 16, 8, 0, 18, 8, 0, 18, 8, 4, 16, 8, 4 }, new[] { 0, 1, 2, 0, 2, 3 });
            Expect(Status.InvalidArgument, "indices", () => b.AddMesh("bad", new double[] { 0, 0, 0 }, new[] { 0, 0, 5 }));
            b.AddDrone(new DroneDesc { Start = new Pose(2, 2, 4, 0), Width = 160, Height = 120, FocalPx = 120 });
            b.AddDrone(new DroneDesc { Start = new Pose(2, 10, 4, 0), Width = 160, Height = 120, FocalPx = 120, Cx = 80, Cy = 60 });
            using (var world = b.Build())
            {
                var i = world.Info;
                Console.WriteLine("built " + i.Drones + " " + i.Actors + " " + i.Faces + " " + i.SetTriangles + " " + i.MapNx + " " + i.MapNy + " " + i.Horizon);
                Check(i.Drones == 2 && i.Actors == 3 && i.SetTriangles == 2 && i.Horizon == horizon, "builder counts");
                using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Sequential, Backend = Backend.Cpu }))
                {
                    Check(plan.DroneCount == 2 && plan.Steps == horizon, "the built world plans");
                    Check(plan.MeanViewReward > 0, "the drones see the actors");
                    Console.WriteLine("builtplan " + B(plan.MeanViewReward));
                }
            }
            Expect(Status.InvalidArgument, "already built", () => b.AddDrone(new DroneDesc { Width = 1, Height = 1, FocalPx = 1 }));
        }
        // Two drones without safety radii may share a start, but no smoothing
        // can part them at t = 0: refused by default, listed when allowed.
        using (var b = new WorldBuilder(new double[64], 8, 8, 1.0, 0, 0, 6, 1.0))
        {
            b.AddActor(new ActorDesc { Length = 0.5, Width = 0.6, Height = 1.8 },
                Enumerable.Range(0, 6).Select(k => new Pose2(6.5, 2.5 + 0.5 * k, Math.PI / 2)).ToArray());
            var drone = new DroneDesc
            {
                Start = new Pose(1.5, 1.5, 4.0, 0), Width = 400, Height = 300, FocalPx = 250, Tilt = 1.2,
                MaxSpeed = 2, MaxYawRate = 1, SafetyRadius = 0,
            };
            b.AddDrone(drone);
            b.AddDrone(drone);
            using (var world = b.Build())
            using (var plan = Planner.Plan(world, null))
            {
                Expect(Status.Infeasible, "trajectory 1's drone", () => plan.Smooth(world, new SmoothOptions()));
                using (var sm = plan.Smooth(world, new SmoothOptions { AllowViolations = true }))
                {
                    var si = sm.Info;
                    Check(!si.Clear && si.Violations >= 1 && si.Drones == 2 && si.Segments == 5, "an unclear smoothing");
                    var v = sm.GetViolation(0);
                    Check(v.Drone == 0 && v.Kind == ViolationKind.Drone && v.Other == 1, "the first violation is drone 0 against 1");
                    Check(v.Time == 0 && v.Distance == 0 && v.Required > 0 && v.X == 1.5 && v.Y == 1.5 && v.Z == 4.0, "at the shared start");
                    Console.WriteLine("violation " + si.Violations + " " + B(v.Required));
                    Expect(Status.OutOfRange, "index", () => sm.GetViolation(si.Violations));
                    Expect(Status.OutOfRange, "index = -1", () => sm.GetViolation(-1));
                }
            }
        }
        // No heights: a flat map.
        using (var b = new WorldBuilder(null, 2, 2, 1.0, 0, 0, 2, 1.0))
        {
            b.AddActor(new ActorDesc(), new[] { new Pose2(1, 1, 0), new Pose2(1, 1, 0) });
            b.AddDrone(new DroneDesc { Start = new Pose(0.5, 0.5, 3, 0) });
            Expect(Status.InvalidArgument, "drones[0].camera", () => b.Build());
        }
    }

    static void Replan(string scenario, string actorsFile)
    {
        using (var world = World.Load(scenario))
        using (var rp = new Replanner(world, new ReplannerOptions { Horizon = 4, Planner = PlannerKind.Sequential, NoBudget = true }))
        using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Sequential, Backend = Backend.Cpu }))
        {
            var info = world.Info;
            Expect(Status.InvalidArgument, "", () => rp.Tick(0));
            Expect(Status.InvalidArgument, "", () => rp.PlanFor(0));
            var drones = Enumerable.Range(0, info.Drones).Select(d => plan.Trajectory(d)[0]).ToArray();
            // The actors' poses now (from the Rust test, which reads the
            // world's own); vp4d predicts the rest of the window.
            var a0 = ReadActors(actorsFile, info.Actors, 0);
            Expect(Status.InvalidArgument, "drones", () => rp.Observe(0, drones.Take(1).ToArray(), a0));
            rp.Observe(0, drones, a0);
            int calls = 0;
            while (!rp.Step(1))
                calls++;
            var ri = rp.Info;
            Check(ri.HasPlan && !ri.InProgress && ri.Drones == info.Drones && ri.Horizon == 4, "a finished tick");
            Check(calls == info.Drones - 1, "Step(1) plans one drone per call: " + calls + " calls in progress");
            for (int d = 0; d < info.Drones; d++)
            {
                var p = rp.PlanFor(d);
                Check(p.Length == 4, "horizon poses");
                Check(p[0].X == drones[d].X && p[0].Y == drones[d].Y, "the plan starts where the drone is");
                Check(p[0].Pitch == world.Drone(d).Pitch && p[0].Pitch == plan.Trajectory(d)[0].Pitch, "replanner poses carry the mount's pitch");
                Console.WriteLine("replan " + d + " " + string.Join(" ", p.Select(q => B(q.X) + " " + B(q.Y) + " " + B(q.Z) + " " + B(q.Yaw))));
            }
            Console.WriteLine("replaninfo " + B(ri.ViewReward) + " " + ri.ViewsRendered);
            Expect(Status.OutOfRange, "drone = " + info.Drones, () => rp.PlanFor(info.Drones));
            Expect(Status.InvalidArgument, "time", () => rp.Observe(0, drones, a0));
            rp.Observe(1, drones, ReadActors(actorsFile, info.Actors, 1));
            rp.Tick(0);
            Check(rp.Info.Time == 1, "second tick at t = 1");
            // Commands: at tau = 0 the plan's pose 0, at tau = step its pose 1;
            // flown one step and fed back with their velocities.
            Expect(Status.InvalidArgument, "", () => { using (var fresh = new Replanner(world, new ReplannerOptions { Horizon = 4 })) fresh.Command(0, 0); });
            for (int k = 0; k < 3; k++)
            {
                var ti = rp.Info;
                var step = ti.StepSeconds;
                Check(step > 0, "a step of seconds");
                var next = new Pose[info.Drones];
                var vel = new Vec2[info.Drones];
                for (int d = 0; d < info.Drones; d++)
                {
                    var p = rp.PlanFor(d);
                    var c0 = rp.Command(d, 0);
                    var c1 = rp.Command(d, step);
                    Check(c0.Drone == d && c0.Time == ti.Time, "the command's drone and time");
                    Check(Math.Abs(c0.X - p[0].X) <= 1e-9 && Math.Abs(c0.Y - p[0].Y) <= 1e-9 && Math.Abs(c0.Z - p[0].Z) <= 1e-9, "the command at tau = 0 is pose 0");
                    Check(Math.Abs(c1.X - p[1].X) <= 1e-9 && Math.Abs(c1.Y - p[1].Y) <= 1e-9 && Math.Abs(c1.Z - p[1].Z) <= 1e-9, "the command at tau = step is pose 1");
                    Check(Math.Abs(c1.Time - (ti.Time + step)) <= 1e-9, "the command's time");
                    Check(!double.IsNaN(c1.Vx + c1.Vy + c1.Vz + c1.Ax + c1.Ay + c1.Az + c1.YawRate) && !double.IsInfinity(c1.Vx + c1.Vy + c1.Vz), "a finite command");
                    next[d] = new Pose(c1.X, c1.Y, c1.Z, c1.Yaw);
                    vel[d] = new Vec2(c1.Vx, c1.Vy);
                }
                Expect(Status.OutOfRange, "", () => rp.Command(info.Drones, 0));
                Expect(Status.OutOfRange, "", () => rp.Command(0, 1e6));
                Expect(Status.InvalidArgument, "", () => rp.Observe(ti.Time + step, next, vel.Take(1).ToArray(), ReadActors(actorsFile, info.Actors, 1)));
                rp.Observe(ti.Time + step, next, vel, ReadActors(actorsFile, info.Actors, 1));
                rp.Tick(0);
            }
        }
        // The 0.4 options reach the native replanner.
        using (var world = World.Load(scenario))
        using (var rp = new Replanner(world, new ReplannerOptions { Horizon = 4, Planner = PlannerKind.Sequential, NoBudget = true, Predictor = Predictor.Observed, KeepOutSigmas = 0, SafetyFilter = false }))
        {
            var info = world.Info;
            var drones = Enumerable.Range(0, info.Drones).Select(d => world.Drone(d).Start).ToArray();
            rp.Observe(0, drones, new Vec2[0], ReadActors(actorsFile, info.Actors, 0));
            rp.Tick(0);
            Check(rp.Info.HasPlan, "a tick with the observed predictor");
            var c = rp.Command(0, 0);
            Check(Math.Abs(c.X - rp.PlanFor(0)[0].X) <= 1e-9, "its command at tau = 0 is pose 0");
        }
    }

    // An offline and a receding simulation (no tick budget, so the same on
    // any machine) with the actors 0.5 m off their script, planned by the
    // view search on the CPU; then the simulator's own planner (no plan
    // options) and the refusals.
    static void Simulate(string scenario)
    {
        using (var world = World.Load(scenario))
        {
            var wi = world.Info;
            var runs = new[]
            {
                new SimulateOptions { Mode = SimulationMode.Offline, Deviation = 0.5, Seed = 7 },
                new SimulateOptions { Mode = SimulationMode.Receding, Horizon = 4, NoBudget = true, Predictor = Predictor.Oracle, Deviation = 0.5, Seed = 7 },
            };
            foreach (var o in runs)
            {
                var name = o.Mode == SimulationMode.Offline ? "offline" : "receding";
                var fractions = new List<double>();
                var plan = new PlanOptions
                {
                    Planner = PlannerKind.ViewSearch,
                    Backend = Backend.Cpu,
                    Progress = f => { fractions.Add(f); return true; },
                };
                using (var sim = Simulation.Run(world, o, plan))
                {
                    var si = sim.Info;
                    var r = sim.ViewRewards;
                    Check(fractions.Count > 0 && fractions.Last() <= 1.0, name + ": progress was reported");
                    for (int i = 1; i < fractions.Count; i++)
                        Check(fractions[i] >= fractions[i - 1], name + ": progress never goes back");
                    Check(si.Mode == o.Mode && si.Drones == wi.Drones && si.Steps == wi.Horizon, name + ": the info's mode, drones and steps");
                    Check(r.Length == si.Steps, name + ": one view reward per step");
                    Check(Math.Abs(r.Average() - si.RealizedMeanViewReward) <= 1e-9 * Math.Abs(si.RealizedMeanViewReward), name + ": the mean of the view rewards");
                    Check(si.Seed == 7 && si.Deviation == 0.5 && si.Predictor == o.Predictor, name + ": the seed, deviation and predictor");
                    Check(si.PlannedMeanViewReward.HasValue == (o.Mode == SimulationMode.Offline), name + ": a planned reward offline only");
                    Check(si.Ticks == (o.Mode == SimulationMode.Offline ? 0 : wi.Horizon - 1), name + ": ticks " + si.Ticks);
                    Check(si.BudgetExhaustedTicks == 0 && si.WallSeconds > 0, name + ": no budget ran out");
                    Check(o.Mode == SimulationMode.Offline ? si.TickMsMax == 0 && si.ViewsRendered == 0 : si.TickMsP50 > 0 && si.TickMsP50 <= si.TickMsP99 && si.TickMsP99 <= si.TickMsMax && si.ViewsRendered > 0,
                          name + ": the tick times and views");
                    var json = sim.ToJson();
                    Check(json.Contains("\"schema\": \"vp4d-simulation/1\"") && json.Contains("\"mode\": \"" + name + "\""), name + ": the JSON's schema and mode");
                    Console.WriteLine("simulation " + name + " " + si.Drones + " " + si.Steps + " " + si.Ticks + " " + si.Collisions + " " + si.ConflictEvents + " " +
                                      si.ActorSafetyViolations + " " + si.ActorSafetyViolationsAtSteps + " " + si.DroneSeparationViolations + " " +
                                      si.SafetyFilteredSegments + " " + si.FallbackPlans + " " + B(si.RealizedMeanViewReward) + " " +
                                      B(si.RealizedMeanViewRewardPerDrone) + " " + (si.PlannedMeanViewReward.HasValue ? B(si.PlannedMeanViewReward.Value) : "none"));
                    for (int t = 0; t < r.Length; t++)
                        Console.WriteLine("simreward " + name + " " + t + " " + B(r[t]));
                    Expect<ObjectDisposedException>("Simulation.Info after Dispose", () => { sim.Dispose(); var i = sim.Info; });
                }
            }
            // No plan options: the simulator's view search at render scale 0.1.
            using (var sim = Simulation.Run(world, new SimulateOptions { Mode = SimulationMode.Offline }))
            {
                var si = sim.Info;
                Check(si.Steps == wi.Horizon && si.Deviation == 0 && si.PlannedMeanViewReward.HasValue, "the default planner's offline run");
                Console.WriteLine("simdefault " + B(si.RealizedMeanViewReward) + " " + B(si.PlannedMeanViewReward.Value));
            }
            Expect(Status.InvalidArgument, "desc.horizon = 1", () => Simulation.Run(world, new SimulateOptions { Horizon = 1 }).Dispose());
            Expect(Status.InvalidArgument, "desc.deviation = NaN", () => Simulation.Run(world, new SimulateOptions { Deviation = double.NaN }).Dispose());
            Expect(Status.InvalidArgument, "desc.budget_ms", () => Simulation.Run(world, new SimulateOptions { BudgetMs = -1 }).Dispose());
            Expect(Status.InvalidArgument, "plan.planner",
                   () => Simulation.Run(world, new SimulateOptions { Mode = SimulationMode.Offline }, new PlanOptions { Planner = PlannerKind.Formation }).Dispose());
            Expect(Status.Cancelled, "",
                   () => Simulation.Run(world, new SimulateOptions { Mode = SimulationMode.Offline }, new PlanOptions { Backend = Backend.Cpu, Progress = f => false }).Dispose());
            Expect(Status.InvalidArgument, "desc.predictor", () => new Replanner(world, new ReplannerOptions { Predictor = Predictor.Oracle }).Dispose());
            Expect<ArgumentNullException>("Simulation.Run(null)", () => Simulation.Run(null));
        }
    }

    static Pose2[] ReadActors(string path, int actors, int t)
    {
        var lines = File.ReadAllLines(path);
        var r = new Pose2[actors];
        foreach (var l in lines)
        {
            var w = l.Split(' ');
            if (int.Parse(w[1]) != t)
                continue;
            r[int.Parse(w[0])] = new Pose2(FromBits(w[2]), FromBits(w[3]), FromBits(w[4]));
        }
        return r;
    }

    // The Rust test writes doubles as their bit patterns: exact, whatever the parser.
    static double FromBits(string hex)
    {
        return BitConverter.Int64BitsToDouble(Convert.ToInt64(hex, 16));
    }

    static void Cluster(string csv)
    {
        using (var model = ImageModel.Load(csv))
        {
            var mi = model.Info;
            Console.WriteLine("model " + mi.Source + " " + mi.Images + " " + mi.Cameras + " " + mi.Points);
            foreach (var opts in new[]
                     {
                         new ClusterOptions { Method = ClusterMethod.Sequence, Size = 3 },
                         new ClusterOptions { Method = ClusterMethod.Grid, Clusters = 4, Ground = new[] { 0.0, 0.0, 1.0, 0.0 } },
                         new ClusterOptions { Method = ClusterMethod.RayGround, Clusters = 3, Seed = 7, Ground = new[] { 0.0, 0.0, 1.0, 0.0 } },
                     })
            {
                using (var g = model.Cluster(opts))
                {
                    var gi = g.Info;
                    Console.WriteLine("grouping " + gi.Method + " " + gi.Groups + " " + (gi.HasMedoids ? 1 : 0) + " " + B(gi.MeanViewAngleDeg) +
                                      " " + (gi.MeanFootprintOverlap.HasValue ? B(gi.MeanFootprintOverlap.Value) : "none"));
                    for (int k = 0; k < gi.Groups; k++)
                        Console.WriteLine("group " + gi.Method + " " + k + " " + string.Join(",", g.Group(k)));
                    Console.WriteLine("medoids " + gi.Method + " " + string.Join(",", g.Medoids));
                    Expect(Status.OutOfRange, "index = " + gi.Groups, () => g.Group(gi.Groups));
                }
            }
            Expect(Status.InvalidArgument, "size", () => model.Cluster(new ClusterOptions { Method = ClusterMethod.Sequence, Size = 3, Clusters = 2 }));
        }
        Expect(Status.Io, "missing.csv", () => ImageModel.Load(Path.Combine(Path.GetDirectoryName(csv), "missing.csv")));
    }

    // What a call through the binding costs: the same views one by one, as
    // one batch, and the calls that only copy (run by hand for the figures;
    // the test runs it with one round to keep it working).
    static void Bench(string scenario, int rounds)
    {
        using (var world = World.Load(scenario))
        using (var engine = new Coverage(world, new CoverageOptions { Backend = Backend.Cpu }))
        using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Sequential, Backend = Backend.Cpu }))
        {
            var info = world.Info;
            var poses = plan.Trajectory(0);
            var steps = Enumerable.Range(0, info.Horizon).ToArray();
            Func<string, int, Action, double> time = (what, n, call) =>
            {
                call();
                var sw = System.Diagnostics.Stopwatch.StartNew();
                for (int i = 0; i < n; i++)
                    call();
                var us = sw.Elapsed.TotalMilliseconds * 1000.0 / n;
                Console.WriteLine("bench " + what + " " + us.ToString("F2", System.Globalization.CultureInfo.InvariantCulture) + " us");
                return us;
            };
            time("Query (one view)", rounds * info.Horizon, () => engine.Query(0, 3, poses[3]));
            var batch = time("QueryBatch (" + info.Horizon + " views)", rounds, () => engine.QueryBatch(0, steps, poses));
            Console.WriteLine("bench QueryBatch per view " + (batch / info.Horizon).ToString("F2", System.Globalization.CultureInfo.InvariantCulture) + " us");
            time("Plan.Trajectory (" + info.Horizon + " poses)", rounds * 100, () => plan.Trajectory(1));
            time("World.Info", rounds * 100, () => { var i = world.Info; });
            time("Library.AbiVersion (empty call)", rounds * 1000, () => { var v = Library.AbiVersion; });
        }
    }

    // Four threads share one world and one engine; each plans and queries,
    // and every result equals the serial one (immutable objects, per-thread
    // last errors).
    static void Threads(string scenario)
    {
        using (var world = World.Load(scenario))
        using (var engine = new Coverage(world, new CoverageOptions { Backend = Backend.Cpu }))
        {
            var pose = new Pose(15.5, 1.5, 5.0, Math.PI / 2);
            Func<string> run = () =>
            {
                using (var plan = Planner.Plan(world, new PlanOptions { Planner = PlannerKind.Sequential, Backend = Backend.Cpu }))
                {
                    var faces = engine.Query(0, 1, pose);
                    try { engine.Query(99, 0, pose); } catch (Vp4dException e) { if (!e.Message.Contains("drone = 99")) return "wrong message " + e.Message; }
                    return B(plan.MeanViewReward) + " " + faces.Length + " " + string.Join(" ", faces.Select(f => B(f.Pixels)));
                }
            };
            var serial = run();
            var results = new string[4];
            var threads = Enumerable.Range(0, 4).Select(k => new Thread(() => results[k] = run())).ToArray();
            foreach (var t in threads) t.Start();
            foreach (var t in threads) t.Join();
            foreach (var r in results)
                Check(r == serial, "a thread's result " + r + " = the serial " + serial);
            Console.WriteLine("threads " + serial);
        }
    }
}
