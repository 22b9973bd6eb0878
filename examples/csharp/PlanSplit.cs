// Plans a scenario with the C# binding and prints what a game engine would
// consume: the plan's poses, what drone 0's camera sees, the smoothed timeline.
//
//   mcs -langversion:7 -target:library -out:Vp4d.dll bindings/csharp/src/*.cs
//   mcs -langversion:7 -r:Vp4d.dll -out:PlanSplit.exe examples/csharp/PlanSplit.cs
//   LD_LIBRARY_PATH=target/release mono PlanSplit.exe ../shared/corpus/greedy-perspectives/split/seq.yaml
using System;
using System.Globalization;
using Vp4d;

internal static class PlanSplit
{
    // Relative to the repository root; used when no path is given.
    private const string DefaultScenario = "../shared/corpus/greedy-perspectives/split/seq.yaml";

    // Invariant culture: a German locale would otherwise print "1,50" and
    // break anything that parses this output.
    private static string F(double v)
    {
        return v.ToString("0.000", CultureInfo.InvariantCulture);
    }

    private static int Main(string[] args)
    {
        string path = args.Length > 0 ? args[0] : DefaultScenario;
        try
        {
            Run(path);
        }
        catch (Vp4dException e)
        {
            Console.Error.WriteLine("PlanSplit: " + e.StatusName + ": " + e.Message);
            return 1;
        }
        catch (Exception e)
        {
            // DllNotFoundException lands here when libvp4d is not on the loader path.
            Console.Error.WriteLine("PlanSplit: " + e.GetType().Name + ": " + e.Message);
            return 1;
        }
        Console.WriteLine("PlanSplit done");
        return 0;
    }

    private static void Run(string path)
    {
        Console.WriteLine("vp4d " + Library.Version + " (ABI " + Library.AbiVersion + ")");
        using (var world = World.Load(path))
        {
            var info = world.Info;
            Console.WriteLine("world: " + info.Drones + " drones, " + info.Actors + " actors, " + info.Faces +
                " faces, horizon " + info.Horizon + " steps of " + F(info.StepSeconds) + " s");
            for (int d = 0; d < info.Drones; d++)
            {
                // What a game engine's camera and flight model should match.
                var drone = world.Drone(d);
                Console.WriteLine("drone " + d + ": " + drone.Width + "x" + drone.Height + " px, " +
                    F(drone.VerticalFieldOfViewDeg) + " deg vertical, pitch " + F(drone.Pitch) + ", limits " +
                    F(drone.MaxSpeed) + " m/s, " + F(drone.MaxAcceleration) + " m/s^2, " + F(drone.MaxYawRate) + " rad/s");
            }

            // The callback fires many times per plan; report only each quarter.
            int reported = -1;
            var options = new PlanOptions
            {
                Planner = PlannerKind.Sequential,
                Progress = fraction =>
                {
                    int quarter = (int)(fraction * 4.0);
                    if (quarter > reported)
                    {
                        reported = quarter;
                        Console.WriteLine("  progress " + (quarter * 25) + "%");
                    }
                    return true; // false would cancel with Status.Cancelled
                },
            };

            using (var plan = Planner.Plan(world, options))
            {
                Console.WriteLine("mean view reward " + F(plan.MeanViewReward) + " over " + plan.Steps + " steps");
                for (int d = 0; d < plan.DroneCount; d++)
                {
                    var tr = plan.Trajectory(d);
                    Console.WriteLine("drone " + d + ": " + tr.Length + " poses");
                    // First, middle and last pose are enough to see the path.
                    foreach (int t in new[] { 0, tr.Length / 2, tr.Length - 1 })
                    {
                        var p = tr[t];
                        Console.WriteLine("  t=" + t + " x=" + F(p.X) + " y=" + F(p.Y) + " z=" + F(p.Z) +
                            " yaw=" + F(p.Yaw) + " pitch=" + F(p.Pitch));
                    }
                }

                var start = plan.Trajectory(0)[0];
                using (var coverage = new Coverage(world, 0))
                {
                    var seen = coverage.Query(0, 0, start);
                    Console.WriteLine("drone 0 at t=0 sees " + seen.Length + " faces (" + coverage.BackendName + ")");
                    foreach (var f in seen)
                        Console.WriteLine("  actor " + f.Actor + " face " + f.Face + ": " + F(f.Pixels) + " px, " +
                            F(f.Ppa) + " px/m^2");

                    // Errors carry a status and a message naming the bad
                    // argument; they leave the engine usable.
                    try
                    {
                        coverage.Query(info.Drones + 5, 0, start);
                    }
                    catch (Vp4dException e)
                    {
                        Console.WriteLine("expected error: " + e.Status + ": " + e.Message);
                    }
                }

                using (var smooth = plan.Smooth(world, new SmoothOptions()))
                {
                    var s = smooth.Info;
                    var samples = smooth.Samples(0);
                    Console.WriteLine("smoothed: " + F(s.Duration) + " s (plan " + F(s.PlanDuration) + " s), " +
                        samples.Length + " samples of drone 0 at " + F(s.SampleRate) + " Hz, clear " + s.Clear);
                }
            }
        }
    }
}
