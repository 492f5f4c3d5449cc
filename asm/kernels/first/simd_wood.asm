; simd_wood.asm -- SIMD_Wood_Linear and SIMD_Wood_Sqrt: the wood colours of a scanline
; from its turbulence, four pixels per iteration (and their _UV forms for the
; perspective-corrected pass).
;
; Implements the article's section 4 ("Wood"): the algorithm "at texel location
; x = (u,v)": 1. r = sqrt(u^2 + v^2) (SIMD_Wood_Sqrt, from sqrtTable) or r = |u - v|
; (SIMD_Wood_Linear, "a fast, parallel absolute value calculation"); 2. turbulence(x)
; (already in turbulenceBuf, from SIMD_Octave); 3. i = 10 * r + 15 * turbulence(x);
; 4. wood(x) = Wood[i]. The article's own code (Appendices B and G) is not in our copy.
;
; Fixed point (details in the INCLUDEd fragments):
;   u, v       10.22 texels, signed (00400000h = 1.0)
;   r          R = 4r, Q9 texels (512 = 1.0), wrapped mod 1024 (PAND): seamless, as
;              the rings repeat every 51.2 R; sqrt input q = 256 r^2 clamped to 0..2047,
;              R = sqrtTable[q]: the sqrt variant is exact for u^2 + v^2 < 8 texels^2
;   t          T = 4t, the turbulence buffer's Q8 (256 = 1.0), clamped to 0..255
;   i          10 r + 15 t = (10 R + 15 T) >> 2, at most 3513 < 6000
; The routines read turbulenceBuf and overwrite it with the colours, as Listing 1 expects
; ("memcpy(screen_buffer, turbulenceBuf, ...)" after SIMD_Wood_*).
;
; Entry   SIMD_Wood_Linear / SIMD_Wood_Sqrt (NEAR, cdecl), the article's calls:
;           SIMD_Wood_Linear(u_init, v_init, du, dv, alignPixNum)
;         u_init, v_init, du, dv  10.22, pixel p at (u_init + p du, v_init + p dv)
;         alignPixNum             pixels, a multiple of 4 (0 allowed), at most 1024
; Entry   SIMD_Wood_Linear_UV / SIMD_Wood_Sqrt_UV (NEAR, cdecl):
;           SIMD_Wood_Linear_UV(uvTable, alignPixNum)
;         uvTable as for SIMD_Octave_UV (perspective_setup.asm's uv_out: pixels 4k+1 and
;         4k+3 only); the even pixels' U and V are averaged from their odd neighbours
;         (tex_uv_u.inc), and pixel 0 takes pixel 1's.
; Tables  sqrtTable DW 2048, woodTable DW 6000 (565 or 555): written by the harness
;         (pentsim/kernels/tables.py). turbulenceBuf is passes.asm's.
; Registers  preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM0-MM7; ends with EMMS.
; Module  INCLUDEd by passes.asm; no END here. (EXTERN turbulenceBuf: passes.asm defines
;         it; pentsim resolves the definition first. Real MASM would want EXTERNDEF.)
; Report  regions wood_linear_loop, wood_sqrt_loop, wood_linear_uv_loop, wood_sqrt_uv_loop
;         (one group of four pixels each).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Wood_Linear, SIMD_Wood_Sqrt, SIMD_Wood_Linear_UV, SIMD_Wood_Sqrt_UV
EXTERN turbulenceBuf:WORD


.DATA
woodRWrap   DQ  000003FF000003FFh   ; R mod 1024, per dword
woodRWrapW  DQ  03FF03FF03FF03FFh   ; R mod 1024, per word
wood00FFW   DQ  00FF00FF00FF00FFh   ; 255 per word: the T clamp
woodQMax    DQ  07FF07FF07FF07FFh   ; 2047: the last sqrtTable entry
wood10      DQ  000A000A000A000Ah   ; 10
wood15      DQ  000F000F000F000Fh   ; 15
sqrtTable   DW  2048 DUP(0)
woodTable   DW  6000 DUP(0)

.CODE
; Arguments, from EAX after tex_enter.inc (above its four pushes and the return address).
TEX_ARGS = 20
_wood_u$   = TEX_ARGS
_wood_v$   = TEX_ARGS + 4
_wood_du$  = TEX_ARGS + 8
_wood_dv$  = TEX_ARGS + 12
_wood_n$   = TEX_ARGS + 16
_wooduv_uv$ = TEX_ARGS
_wooduv_n$  = TEX_ARGS + 4

SIMD_Wood_Linear PROC NEAR
INCLUDE tex_enter.inc
INCLUDE wood_start.inc
        jz    wl_done
wl_quad:
; PMMX-BEGIN wood_linear_loop
INCLUDE wood_r_linear.inc
INCLUDE wood_index.inc
INCLUDE tex_lookup.inc
        paddd mm0, QWORD PTR TEX_STEPU[esp]
        paddd mm1, QWORD PTR TEX_STEPU[esp]
        paddd mm2, QWORD PTR TEX_STEPV[esp]
        paddd mm3, QWORD PTR TEX_STEPV[esp]
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    wl_quad
; PMMX-END
wl_done:
INCLUDE tex_leave.inc
SIMD_Wood_Linear ENDP

SIMD_Wood_Sqrt PROC NEAR
INCLUDE tex_enter.inc
INCLUDE wood_start.inc
        jz    ws_done
ws_quad:
; PMMX-BEGIN wood_sqrt_loop
INCLUDE wood_r_sqrt.inc
INCLUDE wood_index.inc
INCLUDE tex_lookup.inc
        paddd mm0, QWORD PTR TEX_STEPU[esp]
        paddd mm1, QWORD PTR TEX_STEPU[esp]
        paddd mm2, QWORD PTR TEX_STEPV[esp]
        paddd mm3, QWORD PTR TEX_STEPV[esp]
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    ws_quad
; PMMX-END
ws_done:
INCLUDE tex_leave.inc
SIMD_Wood_Sqrt ENDP

SIMD_Wood_Linear_UV PROC NEAR
INCLUDE tex_enter.inc
INCLUDE wood_uv_start.inc
        jz    wluv_done
wluv_quad:
; PMMX-BEGIN wood_linear_uv_loop
INCLUDE tex_uv_u.inc
INCLUDE tex_uv_v.inc
INCLUDE wood_r_linear.inc
INCLUDE wood_index.inc
INCLUDE tex_lookup.inc
        add   ebp, 16
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    wluv_quad
; PMMX-END
wluv_done:
INCLUDE tex_leave.inc
SIMD_Wood_Linear_UV ENDP

SIMD_Wood_Sqrt_UV PROC NEAR
INCLUDE tex_enter.inc
INCLUDE wood_uv_start.inc
        jz    wsuv_done
wsuv_quad:
; PMMX-BEGIN wood_sqrt_uv_loop
INCLUDE tex_uv_u.inc
INCLUDE tex_uv_v.inc
INCLUDE wood_r_sqrt.inc
INCLUDE wood_index.inc
INCLUDE tex_lookup.inc
        add   ebp, 16
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    wsuv_quad
; PMMX-END
wsuv_done:
INCLUDE tex_leave.inc
SIMD_Wood_Sqrt_UV ENDP
