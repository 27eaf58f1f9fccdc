// Stand-in for UnityEngine.dll: exactly the types and members swaygen's generated C# uses, with
// the signatures and namespaces of Unity's scripting reference, so that mcs can type-check the
// generated code without Unity. Bodies do nothing useful: this assembly is never run inside
// Unity, only compiled against (and loaded by the pure-logic checks in swaygen's tests).
using System;
using System.Collections.Generic;

namespace UnityEngine
{
    public class Object
    {
        public string name { get { return null; } set { } }

        // Unity overloads == so that destroyed objects compare equal to null.
        public static bool operator ==(Object x, Object y) { return ReferenceEquals(x, y); }
        public static bool operator !=(Object x, Object y) { return !ReferenceEquals(x, y); }
        public static implicit operator bool(Object exists) { return !ReferenceEquals(exists, null); }
        public override bool Equals(object other) { return ReferenceEquals(this, other); }
        public override int GetHashCode() { return 0; }

        public static T[] FindObjectsOfType<T>() where T : Object { throw new NotImplementedException(); }
        public static T[] FindObjectsByType<T>(FindObjectsSortMode sortMode) where T : Object { throw new NotImplementedException(); }
    }

    public enum FindObjectsSortMode { None = 0, InstanceID = 1 }

    public class Component : Object
    {
        public Transform transform { get { throw new NotImplementedException(); } }
    }

    public class Behaviour : Component
    {
        public bool enabled { get { return false; } set { } }
    }

    public class MonoBehaviour : Behaviour { }

    public class Transform : Component
    {
        public Vector3 position { get { return default(Vector3); } set { } }
    }

    public class Renderer : Component
    {
        public Material sharedMaterial { get { return null; } set { } }
        public Material[] sharedMaterials { get { return null; } set { } }
    }

    public class ScriptableObject : Object { }

    public class Shader : Object
    {
        public static void SetGlobalFloat(string name, float value) { }
        public static void SetGlobalVector(string name, Vector4 value) { }
        public static void SetGlobalVectorArray(string name, Vector4[] values) { }
        public static void SetGlobalVectorArray(string name, List<Vector4> values) { }
    }

    public class Material : Object
    {
        public Shader shader { get { return null; } set { } }
        public int renderQueue { get { return 0; } set { } }
        public void EnableKeyword(string keyword) { }
        public void DisableKeyword(string keyword) { }
        public bool IsKeywordEnabled(string keyword) { return false; }
        public bool HasProperty(string name) { return false; }
        public void SetFloat(string name, float value) { }
        public float GetFloat(string name) { return 0f; }
        public void SetOverrideTag(string tag, string val) { }
    }

    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 zero { get { return default(Vector3); } }
        public static Vector3 up { get { return new Vector3(0f, 1f, 0f); } }
        public Vector3 normalized { get { return default(Vector3); } }
        public float sqrMagnitude { get { return 0f; } }
        public static Vector3 operator +(Vector3 a, Vector3 b) { return default(Vector3); }
        public static Vector3 operator -(Vector3 a, Vector3 b) { return default(Vector3); }
        public static Vector3 operator *(Vector3 a, float d) { return default(Vector3); }
        public static Vector3 operator /(Vector3 a, float d) { return default(Vector3); }
    }

    public struct Vector4
    {
        public float x, y, z, w;
        public Vector4(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Vector4 zero { get { return default(Vector4); } }
    }

    public struct Mathf
    {
        public const float Deg2Rad = 0.017453292f;
        public static float Sin(float f) { return 0f; }
        public static float Cos(float f) { return 0f; }
        public static float Max(float a, float b) { return 0f; }
        public static int Min(int a, int b) { return 0; }
        public static float PerlinNoise(float x, float y) { return 0f; }
    }

    public class Time
    {
        public static float time { get { return 0f; } }
        public static double timeAsDouble { get { return 0.0; } }
        public static float deltaTime { get { return 0f; } }
    }

    public class Debug
    {
        public static void LogWarning(object message) { }
    }

    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public sealed class SerializeField : Attribute { }

    public abstract class PropertyAttribute : Attribute { }

    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = true)]
    public class HeaderAttribute : PropertyAttribute
    {
        public readonly string header;
        public HeaderAttribute(string header) { this.header = header; }
    }

    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public sealed class RangeAttribute : PropertyAttribute
    {
        public readonly float min, max;
        public RangeAttribute(float min, float max) { this.min = min; this.max = max; }
    }

    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public class TooltipAttribute : PropertyAttribute
    {
        public readonly string tooltip;
        public TooltipAttribute(string tooltip) { this.tooltip = tooltip; }
    }
}

namespace UnityEngine.Rendering
{
    public enum BlendMode
    {
        Zero = 0, One = 1, DstColor = 2, SrcColor = 3, OneMinusDstColor = 4, SrcAlpha = 5,
        OneMinusSrcColor = 6, DstAlpha = 7, OneMinusDstAlpha = 8, SrcAlphaSaturate = 9,
        OneMinusSrcAlpha = 10,
    }

    public enum RenderQueue
    {
        Background = 1000, Geometry = 2000, AlphaTest = 2450, GeometryLast = 2500,
        Transparent = 3000, Overlay = 4000,
    }
}
