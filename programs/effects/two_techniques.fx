// Two techniques over one base map: a tinted modulate and a bump-free detail blend.
// ps14 check programs/effects/two_techniques.fx lists and checks every pass.
#define TINT_REG c1

float4 tint : register(c1) = { 1.0, 0.8, 0.6, 1.0 };
float4 fogColour = { 0.5, 0.5, 0.5, 1.0 };   // no register: not a shader constant
texture baseMap;

sampler baseSampler = sampler_state
{
    Texture = <baseMap>;
    MinFilter = Linear;
    MagFilter = Linear;
    AddressU = Clamp;
    AddressV = Clamp;
};

float4 unusedHlsl(float2 uv : TEXCOORD0) : COLOR
{
    return float4(uv, 0, 1);   // HLSL functions are skipped
}

technique Tinted
{
    pass Base
    {
        ZEnable = true;
        Sampler[0] = (baseSampler);
        PixelShader = asm
        {
            ps.1.4
            ; Stages: 0 = base map (2D)
            texld r0, t0
            mul r0.rgb, r0, TINT_REG +
            mov r0.a, r0
        };
    }
}

technique Detail
{
    pass Blend
    {
        MinFilter[0] = Point;
        MagFilter[0] = Point;
        PixelShaderConstant[2] = { 0.25, 0.25, 0.25, 1.0 };
        PixelShader = asm
        {
            ps.1.4
            ; Stages: 0 = base map (2D)
            def c0, 0.5, 0.5, 0.5, 1.0
            texld r0, t0
            lrp r0, c0, r0, c2
        };
    }
    pass Compiled
    {
        VertexShader = compile vs_1_1 unusedHlsl();
        PixelShader = compile ps_1_4 unusedHlsl();
    }
}
