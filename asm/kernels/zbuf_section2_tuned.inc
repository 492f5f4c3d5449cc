; zbuf_section2_tuned.inc -- the article's Z-buffer Section #2 (asm/article/zbuf_section2.inc,
; printed code, kept verbatim there), restructured for the U/V pipes: the same four-pixel
; merge, the same bits in the screen and the Z-buffer, in 21 instructions instead of 27 (ADD EAX, 8 included).
;
; What changed, and why (clocks are the P55C model's, warm, per group of four pixels;
; asm/kernels/zbuf_part2_tuned.asm runs it the way asm/article/zbuf_part2.asm runs the
; printed one, so `pentsim diff` shows both):
;   * low_z, high_z and z_inc live in MM6, MM7, MM5 across the scanline instead of in
;     memory: the two MOVQ MM0, z_inc / PADDD MM0, [z] / MOVQ [z], MM0 updates (six U-only
;     memory instructions, each store waiting a clock for its data) become two PADDDs
;     that pair with anything. The caller loads them after section #1 and stores them back
;     after the last group, for sections #3 and #4.
;   * The Z-buffer pointer lives in ESI across the scanline instead of in z_buffer: no
;     PUSH ESI / MOV ESI, z_buffer / ADD z_buffer, 8 (a read-modify-write, 3 clocks) /
;     POP ESI per group. The caller stores it back after the loop.
;   * One offset register (EAX, negative, counting up to 0) indexes the colours, the
;     screen and the Z-buffer ([EBX+EAX], [EDI+EAX], [ESI+EAX] point at the group), so the
;     loop control is ADD EAX, 8 (here, early, where it pairs and its AGI is hidden) and
;     the caller's JNZ, instead of three pointer ADDs and a DEC.
;   * The mask is copied into two registers (MM3 for the screen merge, MM0 for the
;     Z merge) instead of reusing MM3, and the Z steps are moved up between the compare's
;     producers, so the U-only memory instructions each find a register-only partner.
;
; Expects MM5 = z_inc, MM6 = low_z, MM7 = high_z (two 16.16 Z per qword, as section #1
;         leaves them in memory); EAX = -8 x the groups left; EBX, EDI, ESI = the end of
;         the colours, the screen pixels and the Z-buffer words of the groups, so that
;         [EBX+EAX], [EDI+EAX], [ESI+EAX] are this group's four.
; Does    writes the group's 8 bytes at [EDI+EAX] and [ESI+EAX] (the pixels whose new Z is
;         less than the old one, signed, as the printed section), steps MM6, MM7 by MM5,
;         adds 8 to EAX (ZF set after the last group: the caller's JNZ loops on it; no
;         instruction after the ADD changes the flags). Clobbers MM0-MM4.

        movq  mm1, [ebx+eax]            ; the group's four colours
        movq  mm4, mm6
        movq  mm2, mm7
        psrad mm4, 16                   ; integer parts of the low pair
        movq  mm0, [esi+eax]            ; the four old Z
        psrad mm2, 16                   ; ... of the high pair
        paddd mm6, mm5                  ; step low_z (its old value is in MM4 now)
        packssdw mm4, mm2               ; MM4 = the four new Z
        paddd mm7, mm5                  ; step high_z
        pcmpgtw mm0, mm4                ; old > new: draw
        add   eax, 8                    ; the next group (the caller's JNZ tests it)
        pand  mm1, mm0                  ; new colours where drawn
        movq  mm3, mm0
        movq  mm2, mm0
        pandn mm3, [edi+eax-8]          ; old pixels elsewhere
        pand  mm0, mm4                  ; new Z where drawn
        pandn mm2, [esi+eax-8]          ; old Z elsewhere
        por   mm1, mm3
        movq  [edi+eax-8], mm1          ; write the four pixels
        por   mm0, mm2
        movq  [esi+eax-8], mm0          ; and their Z
