; wood_uv_start.inc -- set-up of SIMD_Wood_Linear_UV and SIMD_Wood_Sqrt_UV, right after
; tex_enter.inc (arguments uvTable, alignPixNum). Sets EBP = uvTable, TEX_PREVU/V = U, V
; of pixel 1 (pixel 0 takes pixel 1's coordinates), ESI = woodTable, then
; tex_buffer.inc (EDI, TEX_END, ZF = no pixels). Clobbers ECX, EDX.

        mov   ebp, _wooduv_uv$[eax]
        mov   ecx, [ebp+4]
        mov   TEX_PREVU[esp], ecx
        mov   ecx, [ebp+12]
        mov   TEX_PREVV[esp], ecx
        mov   esi, OFFSET woodTable
        mov   ecx, _wooduv_n$[eax]
INCLUDE tex_buffer.inc
