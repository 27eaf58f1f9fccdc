// Stand-in for UnityEditor.dll: the members swaygen's generated ShaderGUI uses, with the
// signatures of Unity's scripting reference (compiled against, never run).
using UnityEngine;

namespace UnityEditor
{
    public class Editor : ScriptableObject
    {
        public UnityEngine.Object[] targets { get { return null; } }
    }

    public class MaterialEditor : Editor { }

    public sealed class MaterialProperty { }

    public abstract class ShaderGUI
    {
        public virtual void OnGUI(MaterialEditor materialEditor, MaterialProperty[] properties) { }
        public virtual void AssignNewShaderToMaterial(Material material, Shader oldShader, Shader newShader) { }
        public virtual void ValidateMaterial(Material material) { }
    }

    public sealed class EditorGUI
    {
        public static void BeginChangeCheck() { }
        public static bool EndChangeCheck() { return false; }
    }
}
