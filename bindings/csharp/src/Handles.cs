// SafeHandle subclasses own the native objects: the runtime frees each one
// exactly once, on Dispose or, if the caller forgot, on finalisation, and
// never while a P/Invoke call is using it (the marshaller holds a reference
// on every SafeHandle argument for the call's duration).
using System;
using System.Runtime.InteropServices;

namespace Vp4d
{
    /// <summary>Base of the handles: NULL is the invalid value, as in C.</summary>
    internal abstract class Vp4dHandle : SafeHandle
    {
        protected Vp4dHandle() : base(IntPtr.Zero, true) { }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }
    }

    internal sealed class WorldHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_world_free(handle); return true; }
    }

    internal sealed class WorldBuilderHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_world_builder_free(handle); return true; }
    }

    internal sealed class CoverageHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_coverage_free(handle); return true; }
    }

    internal sealed class PlanHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_plan_free(handle); return true; }
    }

    internal sealed class ReplannerHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_replanner_free(handle); return true; }
    }

    internal sealed class SimulationHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_simulation_free(handle); return true; }
    }

    internal sealed class SmoothHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_smooth_free(handle); return true; }
    }

    internal sealed class ImageModelHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_image_model_free(handle); return true; }
    }

    internal sealed class GroupingHandle : Vp4dHandle
    {
        protected override bool ReleaseHandle() { Native.vp4d_grouping_free(handle); return true; }
    }

    /// <summary>
    /// Base of the public objects: owns one handle, disposes it, and refuses
    /// use after Dispose with <see cref="ObjectDisposedException"/> (a freed
    /// native object must never be passed to vp4d).
    /// </summary>
    public abstract class NativeObject : IDisposable
    {
        internal readonly SafeHandle Handle;

        internal NativeObject(SafeHandle handle)
        {
            Handle = handle;
        }

        /// <summary>True once <see cref="Dispose"/> has freed the native object.</summary>
        public bool IsDisposed
        {
            get { return Handle.IsClosed; }
        }

        /// <summary>
        /// Frees the native object. Safe to call more than once. A call on
        /// another thread still using the object is not cut short: the native
        /// object is freed when that call returns. Objects made from this one
        /// (an engine or a plan from a world) stay valid: they hold their own
        /// copy of what they need.
        /// </summary>
        public void Dispose()
        {
            Handle.Dispose();
        }

        internal void CheckAlive()
        {
            if (Handle.IsClosed || Handle.IsInvalid)
                throw new ObjectDisposedException(GetType().Name);
        }
    }
}
