; zbuf_part2_tuned.asm -- runs the tuned Z-buffer Section #2 (zbuf_section2_tuned.inc) the
; way asm/article/zbuf_part2.asm runs the printed one: the same inputs, outputs, entry and
; region name, so `pentsim diff asm/article/zbuf_part2.asm asm/kernels/zbuf_part2_tuned.asm`
; compares the two group by group.
;
; Computes  what zbuf_part2.asm computes (its header): for each group g = 0 .. n_groups-1,
;           the four new Z from low_z/high_z (stepped by z_inc after every group) against
;           the Z-buffer words; the drawn pixels' colours to the screen and their Z to the
;           Z-buffer.
; Entry     zbuf_part2 (NEAR, no arguments; returns with RET)
; Inputs    low_z, high_z, z_inc, n_groups, x0, colors, screen, zbuf as zbuf_part2.asm
; Outputs   screen, zbuf; low_z, high_z advanced by n_groups * z_inc; z_buffer = OFFSET
;           zbuf + 2*x0 + 8*n_groups: the same as zbuf_part2.asm leaves them.
; Registers Preserves EBX, ESI, EDI; clobbers EAX, ECX, MM0-MM7; ends with EMMS.
; Report    region zbuf_section2 = the tuned section alone, once per group.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_part2

MAXPIX = 256                    ; pixels per buffer

.DATA
high_z      DQ  0001180000110000h   ; | 17.5 | 17.0 |
low_z       DQ  0001080000100000h   ; | 16.5 | 16.0 |
z_inc       DQ  0002000000020000h   ; |  2.0 |  2.0 |
colors      DW  MAXPIX DUP(0)
screen      DW  (MAXPIX + 4) DUP(0)   ; + 4: room for x0 <= 3
zbuf        DW  (MAXPIX + 4) DUP(7FFFh)
z_buffer    DD  ?                   ; section #2's Z-buffer pointer (set here)
n_groups    DD  4
x0          DD  0

.CODE
zbuf_part2 PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   eax, x0
        mov   ecx, n_groups
        add   eax, eax              ; EAX = 2*x0, byte offset of the span
        lea   ecx, [ecx*8]          ; ECX = bytes of the groups
        mov   edi, OFFSET screen
        mov   esi, OFFSET zbuf
        add   edi, eax
        add   esi, eax
        mov   ebx, OFFSET colors
        add   edi, ecx              ; EDI, ESI, EBX = the ends of the groups
        add   esi, ecx
        add   ebx, ecx
        xor   eax, eax
        sub   eax, ecx              ; EAX = -8 n_groups
        jz    part2_done
        movq  mm5, z_inc
        movq  mm6, low_z
        movq  mm7, high_z
part2_group:
; PMMX-BEGIN zbuf_section2
INCLUDE zbuf_section2_tuned.inc
; PMMX-END
        jnz   part2_group
        movq  low_z, mm6            ; the state section #3 reads
        movq  high_z, mm7
part2_done:
        mov   z_buffer, esi
        pop   edi
        pop   esi
        pop   ebx
        emms
        ret
zbuf_part2 ENDP

END
