; zbuf_section2_z_in.asm -- test data: the article's Z-buffer Section #2 as printed
; (article text lines 716-763), with only the prose lines made comments and trailing
; blanks removed. `MOVQ        MM0, z_in` is KEPT: the printed text defines no z_in
; (asm/article/zbuf_section2.inc corrects it to z_inc), so assembling this file must
; fail with exactly one error, undefined symbol z_in, at line 65, column 18.
; Everything else is declared as asm/article/zbuf_part2.asm declares it.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_section2_z_in

.DATA
high_z      DQ  0011800000110000h
low_z       DQ  0010800000100000h
z_inc       DQ  0002000000020000h
screen      DW  4 DUP(0)
zbuf        DW  4 DUP(7FFFh)
z_buffer    DD  ?

.CODE
zbuf_section2_z_in PROC NEAR
        mov   edi, OFFSET screen
        mov   z_buffer, OFFSET zbuf
        pxor  mm1, mm1
; PMMX-BEGIN zbuf_section2
PUSH        ESI
MOV         ESI, z_buffer  ;ESI = pointer to four Z values being looked at in Z-Buffer.


;Get the new Z-Buffer values for the four pixels being drawn.
MOVQ        MM4, low_z     ;Move two rightmost Z-Buffer values into MM4
PSRAD       MM4, 16        ;Discard the fractional part of the two Z values
MOVQ        MM2, high_z    ;Move the leftmost Z-Buffer values into MM2
PSRAD       MM2, 16        ;Discard the fractional part of the two Z values
PACKSSDW    MM4, MM2       ;Mesh all four Z-Buffer values into one register


;Update the four pixel screen values.
MOVQ        MM2, [ESI]     ;MM2 = the old Z values currently in the Z-Buffer.
PCMPGTW     MM2, MM4       ;Perform a compare between the old and the new Z values.
MOVQ        MM3, MM2       ;Save a copy of MM2 register.
PAND        MM1, MM2       ;MM1 = Colors of current pixel 4 pixels to be drawn.
PANDN       MM3, [EDI]     ;[EDI] = Pointer to existing 4 pixels in the screen buffer.
POR         MM1, MM3       ;"OR" old and new contents together for the 4 pixel colors.
MOVQ      [EDI], MM1       ;Write out the 4 pixels to video memory.


;Update the four Z-Buffer values.
MOVQ        MM3, MM2       ;Save a copy of MM2 register.
PAND        MM2, MM4
PANDN       MM3, [ESI]     ;[ESI] = Pointer to existing 4 Z-Buffer values.
POR         MM2, MM3       ;"OR" old and new contents together for the 4 Z values.
MOVQ      [ESI], MM2       ;Update the Z-Buffer with the 4 new values.


;Update "high_z" components.  This is Z = Z + Z_inc
MOVQ        MM0, z_inc
PADDD       MM0, high_z
MOVQ        high_z, MM0    ;Add Delta_Z to the High Z components.


;Update "low_z" components.  This is Z = Z + Z_inc
MOVQ        MM0, z_in
PADDD       MM0, low_z
MOVQ        low_z, MM0     ;Add Delta_Z to the Low Z components.


;Update the Z-Buffer pointer by four pixels.
ADD         z_buffer, 8    ;z_buffer pointer is incremented eight bytes (4 pixels).


;Restore ESI
POP         ESI
; PMMX-END
        emms
        ret
zbuf_section2_z_in ENDP

END
