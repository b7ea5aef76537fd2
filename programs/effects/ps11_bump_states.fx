// ps.1.1 bump mapping whose texture stage states come from the effect: the bump-environment
// matrix and luminance scale/offset of stage 1 (BumpEnvMat00[1] ... BumpEnvLOffset[1]) and the
// projection of stage 0 (TextureTransformFlags[0] = Count4 | Projected), as ps14 run --bump and
// --projected give them; a flag on the command line wins over the pass's state.
// ps14 check programs/effects/ps11_bump_states.fx lists what each pass applies.

technique Water
{
    pass Luminance
    {
        BumpEnvMat00[1] = 0.5f;
        BumpEnvMat01[1] = 0.0f;
        BumpEnvMat10[1] = 0.0f;
        BumpEnvMat11[1] = 0.5f;
        BumpEnvLScale[1] = 1.0f;
        BumpEnvLOffset[1] = 0.25f;
        TextureTransformFlags[0] = Count4 | Projected;   // the scene's t0 has w = 1
        PixelShader = asm
        {
            ps.1.1
            ; Stages: 0 = du/dv map (2D, signed V8U8 with luminance), 1 = base map (2D)
            tex t0                  ; du, dv and the luminance in blue, t0 projected by w
            texbeml t1, t0          ; the base map moved by M (du, dv), times L * 1.0 + 0.25
            mov r0, t1
        };
    }
    pass Ripple
    {
        // Only the diagonal is set: the other entries keep D3D's default 0.
        BumpEnvMat00[1] = 0.25;
        BumpEnvMat11[1] = 0.25;
        TextureTransformFlags[0] = D3DTTFF_COUNT2;        // no D3DTTFF_PROJECTED: not projected
        PixelShader = asm
        {
            ps.1.1
            ; Stages: 0 = du/dv map (2D, signed V8U8), 1 = base map (2D)
            tex t0
            texbem t1, t0
            mul r0, t1, v0
        };
    }
}
