"""three.js's own names in a built-in material's vertex shader (three 0.187.0): the three target.

The GLSL chunk swaygen adds runs inside three.js's vertex shader, after `#include
<begin_vertex>`: a uniform named like something three.js declares at global scope, or in main()
before that point, would clash with it or be hidden by it.
"""

from __future__ import annotations

import re

from swaygen.back.keywords import Family, words

# WebGLProgram.js's vertex prefix: the uniforms and attributes three.js declares itself.
PREFIX = words(
    """modelMatrix modelViewMatrix projectionMatrix viewMatrix normalMatrix cameraPosition
    isOrthographic instanceMatrix instanceColor morphTexture position normal uv uv1 uv2 uv3
    tangent color skinIndex skinWeight pc_fragColor"""
)
# ShaderChunk (src/renderers/shaders/ShaderChunk/): what `common` and the `*_pars_vertex`
# chunks declare at global scope, and the locals that the vertex chunks before and around
# <begin_vertex> declare in main() (beginnormal, morphnormal, skinbase, skinnormal,
# defaultnormal, begin, batching, envmap, worldpos, shadowmap, ...). Checked against the
# chunks of three@0.187.0 (~/.cache/swaygen/three-0.187.0/three.module.js).
CHUNKS = words(
    """transformed objectNormal objectTangent transformedNormal transformedTangent mvPosition
    worldPosition worldNormal cameraToVertex skinVertex skinned skinMatrix boneMatX boneMatY
    boneMatZ boneMatW batchingMatrix bm im
    pow2 pow3 pow4 max3 average rand precisionSafeLength IncidentLight ReflectedLight
    transformDirection inverseTransformDirection transformNormalByInverseViewMatrix
    transformDirectionByInverseViewMatrix isPerspectiveMatrix equirectUv BRDF_Lambert
    F_Schlick whiteComplement saturate luminance
    bindMatrix bindMatrixInverse boneTexture getBoneMatrix morphTargetBaseInfluence
    morphTargetInfluences morphTargetsTexture morphTargetsTextureSize getMorph batchingTexture
    getBatchingMatrix getIndirectIndex batchingIdTexture batchingColorTexture getBatchingColor
    logDepthBufFC uvTransform displacementMap displacementScale displacementBias
    refractionRatio size scale directionalShadowMatrix spotLightMatrix
    pointShadowMatrix directionalLightShadows spotLightShadows pointLightShadows
    DirectionalLightShadow SpotLightShadow PointLightShadow clippingPlanes
    referencePosition nearDistance farDistance shadowWorldNormal shadowWorldPosition"""
)
WORDS = PREFIX | CHUNKS
PATTERNS = (
    # three.js's defines and the macros its chunks test (USE_MAP, MAP_UV, PI, EPSILON, ...)
    re.compile(r"^[A-Z][A-Z0-9_]*$"),
    # varyings (vUv, vNormal, vViewPosition, vWorldPosition, vMapUv, vColor, ...)
    re.compile(r"^v[A-Z]\w*$"),
    # per-map uv transforms (mapTransform, normalMapTransform, ...)
    re.compile(r"^\w+Transform$"),
)
FAMILY = Family("three", WORDS, PATTERNS, ("USE_MAP", "PI", "vUv", "vNormal", "mapTransform"))
