; zbuf_section4.inc -- Z-Buffer integration template, Section #4: draws the three or
; fewer end pixels with a compare and branch per pixel, all at the constant Z in CX.
;
; Source: "Real-Time Procedural Texturing Techniques Using MMX", Barad, Atkins,
; Gerlitz & Goehring, Gamasutra, 1 May 1998, Z-Buffer integration (technique #1);
; /work/shared/article/procedural-texturing-mmx.txt lines 779-800.
; The code is the article's, verbatim except the erratum below. A fragment: INCLUDEd
; by zbuf_part34.asm and zbuf_scanline.asm after section #3. Defines the labels
; end_pixels and skip_pix (local to the including PROC).
;
; Expects CX  = Z of the end pixels (section #3), ESI = Z-buffer pointer (section #3)
;         EDI = screen pointer of the first end pixel
;         MM3 = the end pixels' colours, first pixel in the low word
;         EDX = number of end pixels, 1..3 (0 would loop 2^32 times: callers skip it)
; Does    for each pixel: if CX < [ESI] (signed) then [EDI] = colour, [ESI] = CX;
;         EDI += 2, ESI += 2, MM3 >>= 16. Ends with EDX = 0. Clobbers EAX.
;
; Errata (every change from the printed text; line numbers are this file's):
;   line 39: trailing blanks after `skip_pix:` removed
;
; Noted, left as printed: JGE skips when new >= old, a signed compare, so a pixel is
; drawn only when its Z is strictly less, the same rule as section #2's PCMPGTW and the
; article's C z_buffer() (the comment says "greater"; equal Z is skipped too). The Z
; is not stepped across the end pixels ("Programmer dilemmas" #2). The 16-bit
; CMP/MOV forms carry a 66h operand-size prefix.

end_pixels:
CMP          CX, [ESI]     ;Compare new Z value against old value in Z-Buffer.
JGE         skip_pix       ;If new Z value is greater than old then skip the pixel write.


MOVD        EAX, MM3       ;Move the previous color to eax


MOV       [EDI], AX        ;Write 16 bit color to video buffer.
MOV       [ESI], CX        ;Write new Z value to Z-Buffer.


skip_pix:
ADD         EDI, 2         ;Increment the pointer to the video buffer.
ADD         ESI, 2         ;Increment the pointer to the Z-Buffer.


PSRLQ       MM3, 16        ;Shift to the next color.
DEC         EDX            ;Decrement the end pixel counter.


JNZ         end_pixels     ;Repeat if there are more pixels to draw.
