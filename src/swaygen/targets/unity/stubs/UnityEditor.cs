// Stand-in for UnityEditor.dll: the members swaygen's generated ShaderGUI and the driver's
// edit-mode code (#if UNITY_EDITOR) use, with the signatures of Unity's scripting reference
// (compiled against; in swaygen's tests nothing here is run).
using UnityEngine;

namespace UnityEditor
{
    public class Editor : ScriptableObject
    {
        public UnityEngine.Object[] targets { get { return null; } }
    }

    public class MaterialEditor : Editor
    {
        public void ShaderProperty(MaterialProperty prop, string label) { }
        public Rect TexturePropertySingleLine(GUIContent label, MaterialProperty textureProp, MaterialProperty extraProperty1) { return default(Rect); }
        public void RenderQueueField() { }
        public bool EnableInstancingField() { return false; }
    }

    public sealed class MaterialProperty
    {
        public enum PropFlags
        {
            None = 0, HideInInspector = 1, PerRendererData = 2, NoScaleOffset = 4, Normal = 8,
            HDR = 16, Gamma = 32, NonModifiableTextureData = 64,
        }

        public string name { get { return null; } }
        public string displayName { get { return null; } }
        public PropFlags flags { get { return PropFlags.None; } }
        public Texture textureValue { get { return null; } set { } }
    }

    public abstract class ShaderGUI
    {
        public virtual void OnGUI(MaterialEditor materialEditor, MaterialProperty[] properties) { }
        public virtual void AssignNewShaderToMaterial(Material material, Shader oldShader, Shader newShader) { }
        public virtual void ValidateMaterial(Material material) { }
        protected static MaterialProperty FindProperty(string propertyName, MaterialProperty[] properties, bool propertyIsMandatory) { return null; }
    }

    public sealed class EditorGUI
    {
        public static void BeginChangeCheck() { }
        public static bool EndChangeCheck() { return false; }
    }

    public sealed class EditorGUILayout
    {
        public static void LabelField(string label, GUIStyle style, params GUILayoutOption[] options) { }
        public static void Space() { }
    }

    public sealed class EditorStyles
    {
        public static GUIStyle boldLabel { get { return null; } }
    }

    public sealed class EditorApplication
    {
        public delegate void CallbackFunction();
        public static CallbackFunction update;
        public static double timeSinceStartup { get { return 0.0; } }
        public static void QueuePlayerLoopUpdate() { }
    }

    public class SceneView : EditorWindow
    {
        public static void RepaintAll() { }
    }

    public class EditorWindow : ScriptableObject { }
}

