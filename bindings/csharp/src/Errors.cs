using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Vp4d
{
    /// <summary>The C ABI's <c>vp4d_status</c> values (<c>VP4D_STATUS_*</c>); numbers are never reused.</summary>
    public enum Status
    {
        /// <summary>Success.</summary>
        Ok = 0,
        /// <summary>A required pointer was NULL.</summary>
        NullArgument = 1,
        /// <summary>A bad value; the message names the field.</summary>
        InvalidArgument = 2,
        /// <summary>A file or text could not be parsed.</summary>
        Parse = 3,
        /// <summary>A file could not be read or written.</summary>
        Io = 4,
        /// <summary>An output buffer was too small (the binding sizes its buffers, so this does not reach callers).</summary>
        BufferTooSmall = 5,
        /// <summary>An index (a drone, an actor, a step, a group) beyond its range.</summary>
        OutOfRange = 6,
        /// <summary>No valid plan or smoothing exists.</summary>
        Infeasible = 7,
        /// <summary>Not available in this build (the GPU backend), or an ABI mismatch.</summary>
        Unsupported = 8,
        /// <summary>The progress callback asked to stop.</summary>
        Cancelled = 9,
        /// <summary>Sliced work is not finished (not an error).</summary>
        InProgress = 10,
        /// <summary>An internal bug in vp4d, caught at the C boundary.</summary>
        Panic = 11,
        /// <summary>
        /// The work would need more memory than <see cref="Library.MemoryBudget"/>
        /// allows (nothing was allocated; the message names the field, the
        /// estimate and the budget), or more elements than a .NET array holds.
        /// ABI 1 reported memory-budget refusals as <see cref="OutOfRange"/>.
        /// </summary>
        TooLarge = 12,
    }

    /// <summary>
    /// A failed vp4d call: <see cref="Status"/> says what kind of failure,
    /// <see cref="Exception.Message"/> is vp4d's own message (it names the
    /// field and the value, e.g. "drone = 7: the world has 2 drones").
    /// Memory-budget refusals are <see cref="Vp4d.Status.TooLarge"/>.
    /// </summary>
    public class Vp4dException : Exception
    {
        /// <summary>The status the C call returned.</summary>
        public Status Status { get; private set; }

        /// <summary>The C name of the status ("VP4D_STATUS_PARSE").</summary>
        public string StatusName
        {
            get { return Library.StatusName(Status); }
        }

        /// <summary>An exception with a status and a message.</summary>
        public Vp4dException(Status status, string message) : base(message)
        {
            Status = status;
        }

        /// <summary>An exception with a status, a message and its cause.</summary>
        public Vp4dException(Status status, string message, Exception inner) : base(message, inner)
        {
            Status = status;
        }

        /// <summary>
        /// Throws for a failed status, with this thread's last-error message.
        /// Must run on the thread that made the call, before any other vp4d
        /// call (the message is per thread); P/Invoke returns on that thread.
        /// </summary>
        internal static void Check(int status)
        {
            if (status == (int)Status.Ok)
                return;
            throw new Vp4dException((Status)status, LastError());
        }

        /// <summary>Like <see cref="Check"/>, but a length query's BUFFER_TOO_SMALL is no failure.</summary>
        internal static void CheckLength(int status)
        {
            if (status != (int)Status.BufferTooSmall)
                Check(status);
        }

        internal static string LastError()
        {
            UIntPtr len;
            int s = Native.vp4d_last_error_copy(null, UIntPtr.Zero, out len);
            if (s != (int)Status.Ok && s != (int)Status.BufferTooSmall)
                return "(no message: vp4d_last_error_copy returned " + s + ")";
            var buf = new byte[(int)len.ToUInt64()];
            if (Native.vp4d_last_error_copy(buf, new UIntPtr((ulong)buf.Length), out len) != (int)Status.Ok)
                return "(no message)";
            return Utf8.FromNulTerminated(buf);
        }
    }

    /// <summary>UTF-8 strings across the boundary (the C ABI's strings are UTF-8 on every platform).</summary>
    internal static class Utf8
    {
        internal static byte[] ToNulTerminated(string s, string argument)
        {
            if (s == null)
                throw new ArgumentNullException(argument);
            if (s.IndexOf('\0') >= 0)
                throw new ArgumentException(argument + " contains a NUL character", argument);
            var n = Encoding.UTF8.GetByteCount(s);
            var bytes = new byte[n + 1];
            Encoding.UTF8.GetBytes(s, 0, s.Length, bytes, 0);
            return bytes;
        }

        internal static string FromNulTerminated(byte[] buf)
        {
            int n = Array.IndexOf(buf, (byte)0);
            return Encoding.UTF8.GetString(buf, 0, n < 0 ? buf.Length : n);
        }

        /// <summary>A static or vp4d-owned C string, copied at once.</summary>
        internal static string FromPointer(IntPtr p)
        {
            if (p == IntPtr.Zero)
                return null;
            int n = 0;
            while (Marshal.ReadByte(p, n) != 0)
                n++;
            var bytes = new byte[n];
            Marshal.Copy(p, bytes, 0, n);
            return Encoding.UTF8.GetString(bytes);
        }
    }

    /// <summary>A buffer-filling C call: <c>(out, cap, len)</c> with the other arguments bound.</summary>
    internal delegate int Fill<T>(T[] buffer, UIntPtr cap, out UIntPtr len);

    /// <summary>Size conversions and the two-call pattern of the buffer-filling C functions.</summary>
    internal static class Sizes
    {
        /// <summary>
        /// Asks for the length (a NULL buffer of capacity 0), then fills an
        /// array of exactly that length. The length cannot change between
        /// the two calls: the objects are immutable, and the replanner is
        /// held under its lock.
        /// </summary>
        internal static T[] Fetch<T>(Fill<T> fill)
        {
            UIntPtr len;
            Vp4dException.CheckLength(fill(null, UIntPtr.Zero, out len));
            var buffer = new T[ToInt(len, "len")];
            Vp4dException.Check(fill(buffer, Of(buffer.Length), out len));
            return buffer;
        }

        /// <summary>The <c>struct_size</c> of an interop struct: its size as marshalled.</summary>
        internal static uint Of<T>() where T : struct
        {
            return (uint)Marshal.SizeOf(typeof(T));
        }

        internal static UIntPtr Of(int n)
        {
            return new UIntPtr((uint)n);
        }

        internal static int ToInt(UIntPtr n, string what)
        {
            ulong v = n.ToUInt64();
            if (v > int.MaxValue)
                throw new Vp4dException(Status.TooLarge, what + " = " + v + ": more than a .NET array holds");
            return (int)v;
        }

        /// <summary>Checks a C# int argument that the C ABI takes as uint32_t.</summary>
        internal static uint Index(int value, string name)
        {
            if (value < 0)
                throw new Vp4dException(Status.OutOfRange, name + " = " + value + ": must not be negative");
            return (uint)value;
        }
    }
}
