using System;
using System.Collections.Generic;
using System.Runtime.InteropServices;

namespace Vp4d
{
    /// <summary>The native library as a whole: versions, the memory budget, status names.</summary>
    public static class Library
    {
        /// <summary>The C ABI version this binding was written against (<c>VP4D_ABI_VERSION</c>).</summary>
        public const uint BindingAbiVersion = 2;

        /// <summary><c>vp4d_abi_version()</c> of the loaded library.</summary>
        public static uint AbiVersion
        {
            get { return Native.vp4d_abi_version(); }
        }

        /// <summary>The loaded library's version ("0.5.0").</summary>
        public static string Version
        {
            get { return Utf8.FromPointer(Native.vp4d_version_string()); }
        }

        /// <summary>
        /// The process-wide memory budget in bytes (4 GiB by default): a plan,
        /// engine or world whose estimate is over it is refused before it
        /// allocates, with <see cref="Status.TooLarge"/>. Setting 0 restores
        /// the default; a budget under 1 MiB is refused.
        /// </summary>
        public static ulong MemoryBudget
        {
            get { return Native.vp4d_get_memory_budget(); }
            set { Vp4dException.Check(Native.vp4d_set_memory_budget(value)); }
        }

        /// <summary>The C name of a status ("VP4D_STATUS_PARSE"; "VP4D_STATUS_UNKNOWN" for others).</summary>
        public static string StatusName(Status status)
        {
            return Utf8.FromPointer(Native.vp4d_status_str((int)status));
        }

        /// <summary>
        /// This thread's last error message ("" after a success), as
        /// <c>vp4d_last_error_message()</c> gives it. The exceptions carry it
        /// already; this is for diagnostics.
        /// </summary>
        public static string LastErrorMessage
        {
            get { return Utf8.FromPointer(Native.vp4d_last_error_message()); }
        }

        private static volatile bool s_checked;

        /// <summary>
        /// Throws <see cref="Vp4dException"/> (<see cref="Status.Unsupported"/>)
        /// when the loaded library's ABI is not the one these declarations
        /// match; runs once, on the first object made.
        /// </summary>
        public static void CheckAbi()
        {
            if (s_checked)
                return;
            uint abi = AbiVersion;
            if (abi != BindingAbiVersion)
                throw new Vp4dException(Status.Unsupported,
                    "the loaded vp4d library has ABI version " + abi + " (" + Version + "); this binding needs " +
                    BindingAbiVersion);
            s_checked = true;
        }
    }

    /// <summary>Pins managed arrays for the duration of one native call (for pointers inside structs).</summary>
    internal sealed class Pins : IDisposable
    {
        private readonly List<GCHandle> _handles = new List<GCHandle>();

        internal IntPtr Add(Array array)
        {
            if (array == null)
                return IntPtr.Zero;
            var h = GCHandle.Alloc(array, GCHandleType.Pinned);
            _handles.Add(h);
            return h.AddrOfPinnedObject();
        }

        public void Dispose()
        {
            foreach (var h in _handles)
                h.Free();
            _handles.Clear();
        }
    }
}
