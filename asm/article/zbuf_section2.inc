; zbuf_section2.inc -- Z-Buffer integration template, Section #2: "After
; initialization, this section draws pixels in multiples of four." One pass = 4 pixels.
;
; Source: "Real-Time Procedural Texturing Techniques Using MMX", Barad, Atkins,
; Gerlitz & Goehring, Gamasutra, 1 May 1998, Z-Buffer integration (technique #1);
; /work/shared/article/procedural-texturing-mmx.txt lines 716-763.
; The code is the article's, verbatim except the errata below. A fragment: INCLUDEd by
; zbuf_part2.asm and zbuf_scanline.asm inside their loop over groups of four pixels.
;
; Expects low_z, high_z, z_inc  DQ  as section #1 leaves them (two 16.16 Z per qword)
;         z_buffer              DD  pointer to this group's four Z-buffer words
;         EDI                       pointer to this group's four screen pixels
;         MM1                       the four new colours (first pixel in the low word)
; Does    writes 8 bytes at [EDI] and at [z_buffer] (the pixels whose new Z is less
;         than the old one, signed), adds z_inc to high_z and low_z, adds 8 to
;         z_buffer. Does NOT advance EDI or reload MM1: the caller must. Clobbers
;         MM0-MM4; saves and restores ESI.
;
; Errata (every change from the printed text; line numbers are this file's):
;   line 39: prose "Get the new Z-Buffer values for ..." made a comment (';' prepended)
;   line 47: prose "Update the four pixel screen values." made a comment
;   line 57: prose "Update the four Z-Buffer values." made a comment
;   line 65: prose 'Update "high_z" components.  This is Z = Z + Z_inc' made a
;            comment (its low_z twin, line 71, is printed with the ';' already)
;   line 66: trailing blanks after `MOVQ        MM0, z_inc` removed
;   line 72: `MOVQ        MM0, z_in` -> `MOVQ        MM0, z_inc`: the printed text
;            defines no z_in; z_inc (section #1) is the step, as in line 66
;
; Noted, left as printed: the MOVQ writes to [EDI] and [ESI] are unaligned unless
; the caller's pointers are 8-aligned (article, "Programmer dilemmas" #1). After
; PSRAD 16 every dword is already in -32768..32767, so PACKSSDW never saturates.
; "rightmost"/"leftmost" in the comments mean register-diagram positions: low_z
; holds the first two pixels of the group (lowest addresses).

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
MOVQ        MM0, z_inc
PADDD       MM0, low_z
MOVQ        low_z, MM0     ;Add Delta_Z to the Low Z components.


;Update the Z-Buffer pointer by four pixels.
ADD         z_buffer, 8    ;z_buffer pointer is incremented eight bytes (4 pixels).


;Restore ESI
POP         ESI
