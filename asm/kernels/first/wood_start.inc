; wood_start.inc -- set-up of SIMD_Wood_Linear and SIMD_Wood_Sqrt, right after
; tex_enter.inc (EAX -> saved registers; arguments u_init, v_init, du, dv, alignPixNum).
; Sets MM0 = | U1 | U0 |, MM1 = | U3 | U2 |, MM2 = | V1 | V0 |, MM3 = | V3 | V2 |,
; TEX_STEPU/V, ESI = woodTable, then tex_buffer.inc (EDI, TEX_END, ZF = no pixels).
; Clobbers ECX, EDX, MM4-MM6.

        mov   ecx, _wood_u$[eax]
        mov   edx, _wood_du$[eax]
INCLUDE tex_pairs.inc
        movq  mm0, mm4
        movq  mm1, mm5
        movq  QWORD PTR TEX_STEPU[esp], mm6
        mov   ecx, _wood_v$[eax]
        mov   edx, _wood_dv$[eax]
INCLUDE tex_pairs.inc
        movq  mm2, mm4
        movq  mm3, mm5
        movq  QWORD PTR TEX_STEPV[esp], mm6
        mov   esi, OFFSET woodTable
        mov   ecx, _wood_n$[eax]
INCLUDE tex_buffer.inc
